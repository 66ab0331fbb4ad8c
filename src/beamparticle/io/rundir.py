"""Run directories that appear whole or not at all, and that replace only what a run wrote.

A run writes into a hidden staging directory beside its target,
``.<name>.<pid>.<random>.partial``; when the run ends without error the staging
directory is renamed to the target (an atomic rename on one file system) with a marker
file, :data:`MARKER`, that says a beamparticle run made it and lists every file the run
wrote (its manifest: it appears with the files, in the same rename). A failed or
interrupted run removes its staging directory and the parent directories it created,
so no half-written result is ever left; staging directories of processes that died
(killed, out of power) are removed by the next run into the same place.

An existing target is replaced only when asked (``overwrite``), and only if it is an
earlier run whose manifest lists everything it holds: a file or directory added since
(notes, plots) is foreign, and the run is refused naming it, before anything is
computed and again before anything is removed; then only the listed files are removed.
Never the current directory or one of its parents, never a directory that holds an
input of the command (``inputs``), never a run of an earlier version without a
manifest. :func:`write_atomically` writes one file whole or not at all.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from beamparticle.errors import InputError

__all__ = [
    "RunDirectory",
    "MARKER",
    "is_run_directory",
    "run_files",
    "foreign_files",
    "check_replaceable",
    "remove_run",
    "is_inside",
    "check_output_file",
    "write_atomically",
]

logger = logging.getLogger(__name__)

#: the file that marks a directory as a run of this program, with the files it wrote
MARKER = ".beamparticle-run"

#: foreign files named in a refusal (the others are counted)
SHOWN_FOREIGN = 5


def _marker(path: Path) -> dict | None:
    """The marker of the directory `path` as a dict (None if absent or not ours)."""
    try:
        data = json.loads((Path(path) / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("program") == "beamparticle" else None


def is_run_directory(path: Path) -> bool:
    """Whether `path` is a run directory written by this program (it holds the marker)."""
    return _marker(path) is not None


def run_files(path: Path) -> frozenset[str] | None:
    """The files the run in `path` wrote (relative POSIX paths, the marker included), or
    None if `path` is no run of this program or one written without a manifest (by an
    earlier version, which did not list its files)."""
    data = _marker(path)
    files = data.get("files") if data else None
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    return frozenset([*files, MARKER])


def _written(directory: Path) -> list[str]:
    """Every file under `directory` (symbolic links not followed), as sorted relative paths."""
    found = []
    for folder, subfolders, files in os.walk(directory):
        here = Path(folder).relative_to(directory)
        found += [(here / name).as_posix() for name in files]
        # a link to a directory is listed as an entry of its own, never entered
        found += [
            (here / name).as_posix() for name in subfolders if (Path(folder) / name).is_symlink()
        ]
    return sorted(name for name in found if name != MARKER)


def foreign_files(path: Path, files: frozenset[str]) -> list[str]:
    """The entries under `path` that `files` (its manifest) does not list, as relative
    paths: a directory that holds no listed file is one entry (``notes/``)."""
    ancestors = {parent.as_posix() for name in files for parent in Path(name).parents}
    foreign = []
    for folder, subfolders, names in os.walk(path):
        here = Path(folder).relative_to(path)
        for name in sorted(subfolders):
            relative = (here / name).as_posix()
            linked = (Path(folder) / name).is_symlink()
            if linked and relative not in files or not linked and relative not in ancestors:
                foreign.append(relative + ("" if linked else "/"))
        subfolders[:] = [n for n in subfolders if (here / n).as_posix() in ancestors]
        foreign += [
            (here / n).as_posix() for n in sorted(names) if (here / n).as_posix() not in files
        ]
    return sorted(foreign)


def _shown(names: list[str]) -> str:
    shown = ", ".join(names[:SHOWN_FOREIGN])
    more = len(names) - SHOWN_FOREIGN
    return shown + (f" and {more} more" if more > 0 else "")


def is_inside(path: str | Path, directory: str | Path) -> bool:
    """Whether `path` is `directory` or lies under it (links resolved)."""
    path, directory = Path(path).resolve(), Path(directory).resolve()
    return path == directory or directory in path.parents


def check_replaceable(
    final: Path, label: str, *, overwrite: bool, inputs: Iterable[str | Path] = ()
) -> None:
    """Raise naming `label` unless `final` (absolute) may receive a new run.

    `final` may be absent or empty; with `overwrite` it may hold an earlier run of this
    program, all of whose files its manifest lists, and none of the command's `inputs`.
    Removes nothing.
    """
    if final.exists() and not final.is_dir():
        raise InputError("expected a directory, found a file", key=label)
    if not (final.is_dir() and any(final.iterdir())):
        return
    inside = [str(p) for p in dict.fromkeys(inputs) if Path(p).exists() and is_inside(p, final)]
    if inside:
        raise InputError(
            f"holds an input of this command ({_shown(inside)}): a run never replaces its "
            "inputs; choose another --out",
            key=label,
        )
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
    files = run_files(final)
    if files is None:
        raise InputError(
            "is a run of an earlier version of beamparticle, which did not list the files "
            "it wrote: --overwrite cannot tell them from yours; remove the directory "
            "yourself, or choose another --out",
            key=label,
        )
    foreign = foreign_files(final, files)
    if foreign:
        raise InputError(
            f"holds files the earlier run did not write ({_shown(foreign)}): --overwrite "
            "replaces only that run's files, and nothing was removed; move them out, or "
            "choose another --out",
            key=label,
        )


def _remove_listed(directory: Path, files: frozenset[str]) -> list[str]:
    """Remove the `files` of `directory` and the directories they leave empty, then
    `directory` if empty; return what is left (entries added after the manifest was
    checked: kept)."""
    for name in files:
        with contextlib.suppress(FileNotFoundError, IsADirectoryError):
            (directory / name).unlink()
    folders = {parent for name in files for parent in (directory / name).parents}
    folders = {f for f in folders if directory in f.parents} | {directory}
    for folder in sorted(folders, key=lambda p: len(p.parts), reverse=True):
        with contextlib.suppress(OSError):
            folder.rmdir()  # only if empty
    return foreign_files(directory, frozenset()) if directory.exists() else []


def remove_run(path: Path, label: str | None = None) -> None:
    """Remove the run directory `path`: the files its manifest lists, nothing else.

    Raises :class:`InputError` naming `label` (default `path`), and removes nothing, if
    `path` is no run with a manifest or holds files the run did not write.
    """
    path = Path(path)
    check_replaceable(path.absolute(), label or str(path), overwrite=True)
    files = run_files(path)
    if files is not None:
        _remove_listed(path, files)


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

    def __init__(
        self,
        final: Path,
        staging: Path,
        overwrite: bool,
        created: Path | None,
        label: str | None = None,
        inputs: tuple[Path, ...] = (),
    ):
        self.final = final
        self.staging = staging
        self.overwrite = overwrite
        self._created = created  # the highest parent directory this run created
        self.label = label or str(final)
        self.inputs = inputs

    @classmethod
    def create(
        cls, out: str | Path, *, overwrite: bool = False, inputs: Iterable[str | Path] = ()
    ) -> RunDirectory:
        """Prepare a run into `out`; raises :class:`InputError` if `out` may not receive it.

        `inputs` are the files and directories the command reads: a run is never
        written over them (:func:`check_replaceable`).
        """
        final = Path(out).absolute()
        inputs = tuple(Path(p) for p in inputs)
        check_replaceable(final, str(out), overwrite=overwrite, inputs=inputs)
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
        return cls(final, staging, overwrite, created, str(out), inputs)

    def path(self, name: str) -> Path:
        """Return the path of the file `name` in the run (parents are created)."""
        target = self.staging / name
        target.parent.mkdir(parents=True, exist_ok=True)
        return target

    def write_json(self, name: str, data: Any) -> Path:
        from beamparticle.io.summary import write_json

        return write_json(self.path(name), data)

    def commit(self) -> None:
        """Move the staged files to the final directory, replacing an earlier run's files.

        The target is checked again first (a file may have been added to it while the
        run computed): a refusal removes nothing of it.
        """
        from beamparticle.version import __version__

        (self.staging / MARKER).write_text(
            json.dumps(
                {
                    "program": "beamparticle",
                    "version": __version__,
                    "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                    "files": _written(self.staging),
                }
            ),
            encoding="utf-8",
        )
        old = None
        if self.final.exists():
            check_replaceable(self.final, self.label, overwrite=self.overwrite, inputs=self.inputs)
            replaced = run_files(self.final) or frozenset()
            old = self.final.with_name(f".{self.final.name}.old-{os.getpid()}")
            self.final.rename(old)
        os.chmod(self.staging, 0o755)
        self.staging.rename(self.final)
        if old is not None:
            left = _remove_listed(old, replaced)
            if left:
                logger.warning(
                    "%s: kept in %s what was added during the run: %s",
                    self.label,
                    old,
                    _shown(left),
                )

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
        if exc_type is not None:
            self.abort()
            return
        try:
            self.commit()
        except BaseException:
            self.abort()
            raise
