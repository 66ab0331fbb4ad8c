"""The output directory of a campaign: created fresh, or resumed if it is the same campaign.

A campaign stores its resolved form (:meth:`~beamparticle.campaigns.resolve.Campaign.resolved`:
its settings and every case x model config as run) in ``OUT/campaign.json`` before it
runs anything. ``--resume`` into the same ``OUT`` compares the campaign with it and
refuses, naming the first keys that differ, a campaign whose file, base studies or
``--quick`` changed: its finished realizations would not belong to it. The staging
directories of the realizations that a killed campaign left half-written are removed.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

from beamparticle.campaigns.resolve import Campaign
from beamparticle.errors import InputError
from beamparticle.io.rundir import is_inside
from beamparticle.io.summary import write_json

__all__ = [
    "check_output",
    "start_output",
    "prepare_output",
    "differences",
    "campaign_inputs",
    "CAMPAIGN_FILE",
]

CAMPAIGN_FILE = "campaign.json"

#: differences named in the message of a refused resume
SHOWN_DIFFERENCES = 3


def _clipped(text: str, width: int = 60) -> str:
    return text if len(text) <= width else text[: width - 3] + "..."


def differences(stored: Any, current: Any, prefix: str = "") -> list[str]:
    """Return ``key: old -> new`` for every leaf that differs between two JSON values."""
    if isinstance(stored, dict) and isinstance(current, dict):
        found = []
        for key in list(stored) + [k for k in current if k not in stored]:
            name = f"{prefix}.{key}" if prefix else str(key)
            if key not in current:
                found.append(f"{name}: {stored[key]!r} -> (removed)")
            elif key not in stored:
                found.append(f"{name}: (absent) -> {current[key]!r}")
            else:
                found += differences(stored[key], current[key], name)
        return found
    if stored != current:
        old, new = _clipped(repr(stored)), _clipped(repr(current))
        return [f"{prefix or 'campaign'}: {old} -> {new}"]
    return []


def _remove_staging(out: Path) -> None:
    """Remove what a killed campaign left half-written: runs, dryings, output files."""
    for staging in sorted(out.glob("**/.seed-*.partial")):
        shutil.rmtree(staging, ignore_errors=True)
    for folder in (out, out / "shared", out / "patterns"):
        for staged in sorted(folder.glob(".*.partial*")):
            if staged.is_file():
                staged.unlink(missing_ok=True)


def _stored(path: Path) -> dict[str, Any]:
    """The resolved campaign stored in `path` (``OUT/campaign.json``), checked for shape."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as error:
        reason = error.strerror if isinstance(error, OSError) else "not valid JSON"
        raise InputError(
            f"cannot read the stored campaign ({reason}): it is not a campaign this "
            "program started; run into another --out",
            key=str(path),
        ) from None
    if not isinstance(data, dict) or not {"code", "settings", "configs"} <= set(data):
        raise InputError(
            "expected the resolved campaign this program stores (a JSON object with code, "
            "settings and configs): run into another --out",
            key=str(path),
        )
    return data


def campaign_inputs(campaign: Campaign) -> list[Path]:
    """The files `campaign` reads: its file, the base study files, the files they name."""
    from beamparticle.study import PATH_KEYS

    inputs = [campaign.source]
    for entry in campaign.file.models.values():
        if isinstance(entry.base, str):
            inputs.append(campaign.source.parent / entry.base)
    for row in campaign.configs:
        for config in row:
            for dotted in PATH_KEYS:
                section, key = dotted.split(".")
                value = getattr(getattr(config, section, None), key, None)
                if value is not None:
                    inputs.append(Path(value))
    return inputs


def _check_writable(out: Path) -> None:
    """Raise naming `out` unless a file can be created in it (or in the parent that
    would hold it): a probe file, removed at once."""
    folder = next((p for p in (out, *out.parents) if p.exists()), None)
    if folder is None or not folder.is_dir():
        raise InputError("cannot create the directory: a parent is a file", key=str(out))
    probe = folder / f".campaign.{os.getpid()}.probe"
    try:
        probe.write_text("", encoding="utf-8")
        probe.unlink()
    except OSError as error:
        raise InputError(f"cannot write there: {error.strerror}", key=str(out)) from None


def check_output(campaign: Campaign, out: Path, *, resume: bool) -> bool:
    """Check that `campaign` may run into `out`; return True if it resumes a run there.

    Writes nothing. Raises :class:`~beamparticle.errors.InputError` if `out` holds
    something else, or holds a campaign and `resume` is false, or holds another
    campaign (the message names the first keys that differ), or holds one of the
    campaign's inputs; with `resume`, if `out` holds no campaign at all (a mistyped
    name would start it afresh); and if nothing can be written there.
    """
    stored_path = out / CAMPAIGN_FILE
    if out.exists() and not out.is_dir():
        raise InputError("expected a directory, found a file", key=str(out))
    empty = not (out.is_dir() and any(out.iterdir()))
    if resume and empty:
        state = "is empty" if out.is_dir() else "does not exist"
        raise InputError(
            f"--resume: the directory {state}, so there is no campaign to resume (check the "
            "name, or run without --resume to start one)",
            key=str(out),
        )
    if empty:
        _check_writable(out)
        return False
    if not stored_path.exists():
        raise InputError(
            "directory exists and holds no campaign (choose another --out)", key=str(out)
        )
    if not resume:
        raise InputError(
            "directory holds a campaign (pass --resume to continue it, or choose another --out)",
            key=str(out),
        )
    inside = [str(p) for p in campaign_inputs(campaign) if p.exists() and is_inside(p, out)]
    if inside:
        raise InputError(
            f"holds an input of the campaign ({', '.join(dict.fromkeys(inside))}): a "
            "campaign never writes where its inputs are; keep them outside --out",
            key=str(out),
        )
    changed = differences(_stored(stored_path), campaign.resolved())
    if changed:
        shown = "; ".join(changed[:SHOWN_DIFFERENCES])
        more = len(changed) - SHOWN_DIFFERENCES
        raise InputError(
            f"the campaign changed since it was started: {shown}"
            + (f" (and {more} more)" if more > 0 else "")
            + "; resume it unchanged, or run it into another --out",
            key=str(out),
        )
    _check_writable(out)
    return True


def start_output(campaign: Campaign, out: Path, *, resumed: bool) -> None:
    """Create `out` with its ``campaign.json`` (a fresh run) or tidy it (a resumed one)."""
    if resumed:
        _remove_staging(out)
        return
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / CAMPAIGN_FILE, campaign.resolved())
    except OSError as error:
        raise InputError(f"cannot write there: {error.strerror}", key=str(out)) from None


def prepare_output(campaign: Campaign, out: Path, *, resume: bool) -> bool:
    """:func:`check_output` then :func:`start_output`; True if a run is resumed."""
    resumed = check_output(campaign, out, resume=resume)
    start_output(campaign, out, resumed=resumed)
    return resumed
