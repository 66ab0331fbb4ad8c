"""Study files: the registry of studies, the loader, and the runner of a run directory.

A :class:`Study` couples a config model (a pydantic model, see
:mod:`beamparticle.config`) with a function ``run(config, run_dir, *, progress) ->
dict`` that computes, writes its files into the run directory and returns its key
results. :func:`run_study` adds what every run records in ``summary.json``: the
config as run, versions, seed and wall time.

Studies are registered by name in :data:`REGISTRY` as ``"module:attribute"`` paths,
imported only when used so that the command line starts fast. :func:`load_study`
reads and validates a TOML file; every problem becomes one
:class:`~beamparticle.errors.InputError` naming the key and the expected value.
"""

from __future__ import annotations

import importlib
import logging
import time
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from beamparticle.errors import InputError
from beamparticle.progress import NullProgress, Progress
from beamparticle.sections import format_validation_error

__all__ = [
    "Study",
    "ProblemSize",
    "SizeLimits",
    "REGISTRY",
    "get_study",
    "parse_study",
    "load_study",
    "run_study",
    "RunOutcome",
]

logger = logging.getLogger(__name__)

#: study name -> "module:attribute" of its :class:`Study`.
REGISTRY: dict[str, str] = {
    "lattice_elastic": "beamparticle.studies.elastic:STUDY",
    "uniaxial_tension": "beamparticle.studies.tension:STUDY",
    "three_point_bending": "beamparticle.studies.bending:STUDY",
    "drying": "beamparticle.studies.drying:STUDY",
    "mazars_uniaxial": "beamparticle.studies.mazars:UNIAXIAL",
    "mazars_bending": "beamparticle.studies.mazars:BENDING",
    "drying_damage": "beamparticle.studies.mazars:DRYING_DAMAGE",
    "surface_cracking": "beamparticle.studies.surface:STUDY",
}


@dataclass(frozen=True)
class ProblemSize:
    """About how many lattice cells and finite elements a study builds, and the keys
    that set them (named in the message when a limit is passed)."""

    cells: float = 0.0
    elements: float = 0.0
    cell_key: str = "lattice.cell_size"
    element_key: str = "mesh.element_size"


@dataclass(frozen=True)
class SizeLimits:
    """The largest problems a run accepts (each takes a few kB of memory a cell or
    element); the command line raises them with ``--max-cells`` and ``--max-elements``."""

    max_cells: float = 2_000_000
    max_elements: float = 2_000_000

    def check(self, size: ProblemSize) -> None:
        """Raise naming the key when `size` passes a limit (or is not a finite size)."""
        for count, limit, key, what, option in (
            (size.cells, self.max_cells, size.cell_key, "cells", "--max-cells"),
            (size.elements, self.max_elements, size.element_key, "elements", "--max-elements"),
        ):
            if not count <= limit:  # also catches inf and NaN (a specimen of 1e308 m)
                raise InputError(
                    f"the problem would have about {count:.3g} {what}, more than the limit "
                    f"of {limit:.3g}: make it coarser, or raise the limit with {option}",
                    key=key,
                )


@dataclass(frozen=True)
class Study:
    """A named virtual experiment: its config model, its run function, its quick version.

    `quick` maps a validated config to the small, fast version of the same study
    (coarser cells or elements, fewer steps) that ``--quick`` runs; it is applied once,
    by :func:`run_study`, and the config as run is what ``summary.json`` records.
    Studies with a ``[shrinkage]`` section also accept ``drying_solver=`` in `run`
    (see :func:`run_study`); those with `shares_stages` accept ``stage_checkpoints=``
    too (a :class:`~beamparticle.lattice.bending.StageCheckpoints`: a lattice's
    shrinkage stage shared by the runs of the same mesh and drying). Those with
    `reads_dryings` compute FE dryings of their own (not from a ``[shrinkage]``
    section) through ``drying_solver=`` too: a campaign lends them its shared dryings,
    computed by the first realization that needs one and read by the others.
    """

    name: str
    config: type
    run: Callable[..., dict[str, Any]]
    description: str = ""
    quick: Callable[[Any], Any] | None = None
    size: Callable[[Any], ProblemSize] | None = None
    shares_stages: bool = False
    reads_dryings: bool = False

    def quick_config(self, config):
        """Return the quick version of `config` (validated; the same if none is defined)."""
        return config if self.quick is None else self.quick(config)


def get_study(name: str) -> Study:
    """Return the registered study `name`; an :class:`InputError` if there is none."""
    target = REGISTRY.get(name)
    if target is None:
        known = ", ".join(sorted(REGISTRY))
        raise InputError(f"expected one of {known}, got {name!r}", key="study")
    module_name, attribute = target.split(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        if error.name and module_name.startswith(error.name):
            raise InputError(
                f"study {name!r} is not available in this version", key="study"
            ) from None
        raise
    return getattr(module, attribute)


def parse_study(data: dict[str, Any], *, source: str | None = None):
    """Validate a study given as a dict (the parsed TOML) and return its config model."""
    name = data.get("study")
    if name is None:
        raise InputError(f"{source or 'study'}: key 'study' is missing", key="study")
    try:
        study = get_study(name)
    except InputError as error:
        raise InputError(f"{source}: {error}" if source else str(error)) from None
    try:
        return study.config.model_validate(data)
    except ValidationError as error:
        raise InputError(format_validation_error(error, source)) from None


def load_study(path: str | Path, *, overrides: dict[str, Any] | None = None):
    """Read and validate the TOML study file at `path`.

    `overrides` (for example ``{"seed": 3}``) replace top-level keys before validation.
    Raises :class:`~beamparticle.errors.InputError` for an unreadable file, bad TOML or
    any invalid key.
    """
    path = Path(path)
    data = _read_toml(path)
    data.update(overrides or {})
    return _resolve_paths(parse_study(data, source=str(path)), path.parent)


def _read_toml(path: Path) -> dict[str, Any]:
    """The TOML table of the UTF-8 file `path` (a byte-order mark is accepted)."""
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise InputError(f"cannot read study file: {error.strerror}", key=str(path)) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise InputError(
            f"the file is not UTF-8 text (byte {error.start} is 0x{raw[error.start]:02x}): "
            "save it as UTF-8",
            key=str(path),
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"not valid TOML: {error}", key=str(path)) from None


#: keys of study files that name files, read relative to the study file's directory
PATH_KEYS = ("lattice.calibration_table",)


def _path_value(config, dotted: str) -> str | None:
    """The value of the file key `dotted` (``section.key``) of `config`, if set."""
    section, key = dotted.split(".")
    return getattr(getattr(config, section, None), key, None)


def _resolve_paths(config, directory: Path):
    """Return `config` with the relative file names of :data:`PATH_KEYS` made absolute
    against `directory` (the study file's), and checked to exist."""
    updates = {}
    for dotted in PATH_KEYS:
        value = _path_value(config, dotted)
        if value is None:
            continue
        target = Path(value) if Path(value).is_absolute() else directory / value
        if not target.is_file():
            raise InputError(f"expected an existing file, got {value!r}", key=dotted)
        updates[dotted] = str(target.resolve())
    if not updates:
        return config
    from beamparticle.sections import with_updates

    return with_updates(config, updates)


@dataclass(frozen=True)
class RunOutcome:
    """What :func:`run_study` produced: the run directory and the summary written."""

    directory: Path
    summary: dict[str, Any]


def run_study(
    config,
    out: str | Path,
    *,
    quick: bool = False,
    overwrite: bool = False,
    progress: Progress | None = None,
    limits: SizeLimits | None = None,
    drying_solver: Callable | None = None,
    stage_checkpoints=None,
    inputs: tuple[str | Path, ...] = (),
) -> RunOutcome:
    """Run the study described by the validated `config` into the directory `out`.

    The files are written to a staging directory that replaces `out` only when the
    study succeeds, so a failed run leaves nothing half-written. `out` must not exist
    (or be empty) unless `overwrite` is true. With `quick` the study's quick version of
    `config` runs (:meth:`Study.quick_config`). A problem larger than `limits` (default
    :class:`SizeLimits`) is refused before anything is built. `drying_solver` replaces
    :func:`~beamparticle.drying.simulate_drying` for the FE drying of a study with
    ``[shrinkage] source = "drying"`` (a callable ``(specimen, drying_config, *,
    progress) -> DryingResult``; a campaign passes one that reads a drying computed
    once for all its realizations); it is passed on to the study only when given.
    `stage_checkpoints` is passed on to a study with :attr:`Study.shares_stages` when
    given (and ignored by the others): its runs share their shrinkage stage.
    `inputs` (the study file) and the files the config names (:data:`PATH_KEYS`) are
    never written over: an `out` that holds one is refused.
    """
    from beamparticle.info import versions
    from beamparticle.io.rundir import RunDirectory
    from beamparticle.io.summary import jsonable

    study = get_study(config.study)
    if quick:
        try:
            config = study.quick_config(config)
        except ValidationError as error:
            raise InputError(format_validation_error(error, "--quick")) from None
    if study.size is not None:
        (limits or SizeLimits()).check(study.size(config))
    progress = progress or NullProgress()
    named = (_path_value(config, dotted) for dotted in PATH_KEYS)
    inputs = (*inputs, *(path for path in named if path is not None))
    with RunDirectory.create(out, overwrite=overwrite, inputs=inputs) as run_dir:
        started = time.perf_counter()
        logger.info("running study %s into %s", study.name, run_dir.final)
        shared = {} if drying_solver is None else {"drying_solver": drying_solver}
        if stage_checkpoints is not None and study.shares_stages:
            shared["stage_checkpoints"] = stage_checkpoints
        results = study.run(config, run_dir, progress=progress, **shared)
        wall_time = time.perf_counter() - started
        summary = {
            "study": study.name,
            "seed": config.seed,
            "quick": quick,
            "wall_time_s": wall_time,
            "results": jsonable(results),
            "config": config.model_dump(mode="json"),
            "versions": versions(),
        }
        run_dir.write_json("summary.json", summary)
    return RunOutcome(directory=run_dir.final, summary=summary)
