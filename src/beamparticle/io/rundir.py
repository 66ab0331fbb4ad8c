"""Run directories that appear whole or not at all, and that replace only earlier runs.

A run writes into a hidden staging directory beside its target,
``.<name>.<pid>.<random>.partial``; when the run ends without error the staging
directory is renamed to the target (an atomic rename on one file system) with a marker
file, :data:`MARKER`, that says a beamparticle run made it. A failed or interrupted run
removes its staging directory and the parent directories it created, so no
half-written result is ever left; staging directories of processes that died (killed,
out of power) are removed by the next run into the same place.

An existing target is replaced only when asked (``overwrite``), and only if it is an
earlier run (it holds the marker): never the current directory or one of its parents,
never a directory that holds anything else. :func:`write_atomically` does the same for
one file.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from beamparticle.errors import InputError

__all__ = ["RunDirectory", "MARKER", "is_run_directory", "check_output_file", "write_atomically"]

#: the file that marks a directory as a run of this program
MARKER = ".beamparticle-run"


def is_run_directory(path: Path) -> bool:
    """Whether `path` is a run directory written by this program (it holds the marker)."""
    marker = Path(path) / MARKER
    try:
        return json.loads(marker.read_text(encoding="utf-8")).get("program") == "beamparticle"
    except (OSError, ValueError, AttributeError):
        return False


def check_replaceable(final: Path, label: str, *, overwrite: bool) -> None:
    """Raise naming `label` unless `final` (absolute) may receive a new run."""
    if final.exists() and not final.is_dir():
        raise InputError("expected a directory, found a file", key=label)
    if not (final.is_dir() and any(final.iterdir())):
        return
    if not overwrite:
        raise InputError(
            "directory exists and is not empty (choose another --out or pass --overwrite)",
            key=label,
        )
    here = Path.cwd().resolve()
    if final.resolve() == here or final.resolve() in here.parents:
        raise InputError(
            "is the current directory or one of its parents: --overwrite never replaces it",
            key=label,
        )
    if not is_run_directory(final):
        raise InputError(
            f"is not a beamparticle run (no {MARKER} in it): --overwrite replaces only "
            "an earlier run, never other files",
            key=label,
        )


def check_output_file(path: Path, label: str, *, overwrite: bool, ours) -> None:
    """Raise naming `label` unless the file `path` can be written (before any computation).

    An existing file is replaced only with `overwrite` and only if ``ours(path)`` says
    this program wrote it; the directory must exist and take a new file.
    """
    path = Path(path)
    if path.is_dir():
        raise InputError("expected a file name, found a directory", key=label)
    if path.exists():
        if not overwrite:
            raise InputError("file exists (pass --overwrite)", key=label)
        if not ours(path):
            raise InputError(
                "is not a file this program wrote: --overwrite never replaces it", key=label
            )
    probe = path.with_name(f".{path.name}.{os.getpid()}.probe")
    try:
        probe.write_text("", encoding="utf-8")
        probe.unlink()
    except OSError as error:
        raise InputError(f"cannot write there: {error.strerror}", key=label) from None


def write_atomically(path: Path, write: Callable[[Path], object]) -> Path:
    """Call ``write(temporary)`` then rename the temporary file to `path`: a reader sees
    the file whole or not at all (a killed writer leaves ``.<stem>.<pid>.partial<suffix>``)."""
    staged = path.with_name(f".{path.stem}.{os.getpid()}.partial{path.suffix}")
    write(staged)
    staged.replace(path)
    return path


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_stale(final: Path) -> None:
    """Remove the staging directories of dead processes beside `final`."""
    parent = final.parent
    if not parent.is_dir():
        return
    for staging in parent.glob(f".{final.name}.*.partial"):
        parts = staging.name[len(final.name) + 2 :].split(".")
        if parts and parts[0].isdigit() and not _alive(int(parts[0])):
            shutil.rmtree(staging, ignore_errors=True)


class RunDirectory:
    """A directory being filled by a run; use :meth:`create` as a context manager.

    ``run_dir.path("name.csv")`` gives the path to write to (inside the staging
    directory); ``run_dir.final`` is where the files will be once the run succeeds.
    """

    def __init__(self, final: Path, staging: Path, overwrite: bool, created: Path | None):
        self.final = final
        self.staging = staging
        self.overwrite = overwrite
        self._created = created  # the highest parent directory this run created

    @classmethod
    def create(cls, out: str | Path, *, overwrite: bool = False) -> RunDirectory:
        """Prepare a run into `out`; raises :class:`InputError` if `out` may not receive it."""
        final = Path(out).absolute()
        check_replaceable(final, str(out), overwrite=overwrite)
        created = None
        missing = [p for p in [final.parent, *final.parent.parents] if not p.exists()]
        if missing:
            created = missing[-1]
        try:
            final.parent.mkdir(parents=True, exist_ok=True)
            _remove_stale(final)
            staging = Path(
                tempfile.mkdtemp(
                    prefix=f".{final.name}.{os.getpid()}.", suffix=".partial", dir=final.parent
                )
            )
        except OSError as error:
            raise InputError(
                f"cannot create the run directory: {error.strerror}", key=str(out)
            ) from None
        return cls(final, staging, overwrite, created)

    def path(self, name: str) -> Path:
        """Return the path of the file `name` in the run (parents are created)."""
        target = self.staging / name
        target.parent.mkdir(parents=True, exist_ok=True)
        return target

    def write_json(self, name: str, data: Any) -> Path:
        from beamparticle.io.summary import write_json

        return write_json(self.path(name), data)

    def commit(self) -> None:
        """Move the staged files to the final directory."""
        from beamparticle import __version__

        (self.staging / MARKER).write_text(
            json.dumps(
                {
                    "program": "beamparticle",
                    "version": __version__,
                    "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                }
            ),
            encoding="utf-8",
        )
        old = None
        if self.final.exists():
            old = self.final.with_name(f".{self.final.name}.old-{os.getpid()}")
            self.final.rename(old)
        os.chmod(self.staging, 0o755)
        self.staging.rename(self.final)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def abort(self) -> None:
        """Remove the staging directory and the parent directories this run created."""
        shutil.rmtree(self.staging, ignore_errors=True)
        if self._created is None:
            return
        directory = self.final.parent
        while True:
            try:
                directory.rmdir()  # only if empty
            except OSError:
                break
            if directory == self._created:
                break
            directory = directory.parent

    def __enter__(self) -> RunDirectory:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abort()
