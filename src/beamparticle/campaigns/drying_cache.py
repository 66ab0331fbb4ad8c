"""The FE drying shared by the realizations of a campaign, computed once and kept on disk.

The drying of a case depends on the specimen (the full rectangle: the notch is cut
after drying) and on its ``[drying]`` section only, not on the seed: all realizations
of a case, and the cases and models that dry the same specimen the same way, share it.
:class:`DryingInput` names one such drying by a hash of its inputs; :func:`save_drying`
writes its :class:`~beamparticle.drying.DryingResult` losslessly to an ``.npz`` file
(the arrays of the result; the mesh and the moisture laws are rebuilt from the inputs,
bit for bit, by :func:`~beamparticle.drying.solver.drying_problem`) and
:func:`load_drying` reads it back. :class:`SharedDrying` is the ``drying_solver`` a
campaign passes to :func:`beamparticle.study.run_study`: it reads the stored drying of
its inputs, and computes it only if it is not there.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from beamparticle.drying import DryingConfig, DryingResult, simulate_drying
from beamparticle.drying.result import DryingStatistics
from beamparticle.drying.solver import drying_problem
from beamparticle.geometry.specimen import Specimen
from beamparticle.io.rundir import write_atomically

__all__ = ["DryingInput", "save_drying", "load_drying", "SharedDrying", "drying_input_of"]

logger = logging.getLogger(__name__)

#: version of the archive layout (part of the key: a new layout is a new file)
ARCHIVE_FORMAT = 1

_ARRAYS = (
    "step_times",
    "step_capillary_pressure",
    "step_mean_saturation",
    "step_outflow",
    "output_indices",
)


@dataclass(frozen=True)
class DryingInput:
    """What an FE drying depends on: the specimen dried and the ``[drying]`` section."""

    specimen: Specimen
    config: DryingConfig

    @property
    def key(self) -> str:
        """A hash (16 hex digits) of the specimen and the drying section."""
        description = {
            "format": ARCHIVE_FORMAT,
            "specimen": dataclasses.asdict(self.specimen),
            "drying": self.config.model_dump(mode="json"),
        }
        text = json.dumps(description, sort_keys=True)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]

    def path(self, directory: str | Path) -> Path:
        """The archive of this drying in `directory`."""
        return Path(directory) / f"drying-{self.key}.npz"


def drying_input_of(config) -> DryingInput | None:
    """Return the drying a study `config` (as run) computes, or None if it has none.

    As :func:`beamparticle.studies.shrinkage.study_shrinkage` does for the bending
    studies: the ``[drying]`` section (default if absent) of the unnotched specimen,
    when ``[shrinkage] source = "drying"``.
    """
    shrinkage = getattr(config, "shrinkage", None)
    if shrinkage is None or shrinkage.source != "drying":
        return None
    specimen = config.specimen.to_specimen().without_notch()
    return DryingInput(specimen, config.drying or DryingConfig())


def save_drying(result: DryingResult, drying: DryingInput, path: str | Path) -> Path:
    """Write `result`, the drying of `drying`, to the ``.npz`` file `path` (atomically)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    statistics = dataclasses.asdict(result.statistics)

    def write(staged: Path) -> None:
        with staged.open("wb") as stream:
            np.savez(
                stream,
                key=np.array(drying.key),
                inputs=np.array(json.dumps(drying.config.model_dump(mode="json"))),
                mesh_x=result.mesh.x,
                mesh_y=result.mesh.y,
                statistics=np.array(json.dumps(statistics)),
                **{name: getattr(result, name) for name in _ARRAYS},
            )

    return write_atomically(path, write)


def load_drying(drying: DryingInput, path: str | Path) -> DryingResult:
    """Return the drying of `drying` stored at `path` by :func:`save_drying`.

    Raises ValueError if the file holds another drying.
    """
    problem = drying_problem(drying.specimen, drying.config)
    with np.load(Path(path), allow_pickle=False) as archive:
        if str(archive["key"]) != drying.key:
            raise ValueError(f"{path}: holds the drying {archive['key']}, not {drying.key}")
        if not (
            np.array_equal(archive["mesh_x"], problem.mesh.x)
            and np.array_equal(archive["mesh_y"], problem.mesh.y)
        ):
            raise ValueError(f"{path}: its mesh is not the mesh of its inputs")
        arrays = {name: np.array(archive[name]) for name in _ARRAYS}
        statistics = DryingStatistics(**json.loads(str(archive["statistics"])))
    return DryingResult(
        mesh=problem.mesh,
        material=problem.material,
        initial_relative_humidity=problem.initial_relative_humidity,
        ambient_relative_humidity=problem.ambient_relative_humidity,
        shrinkage_coefficient=problem.shrinkage_coefficient,
        statistics=statistics,
        **arrays,
    )


@dataclass(frozen=True)
class SharedDrying:
    """A ``drying_solver`` that reads the dryings stored in `directory`.

    Called as :func:`~beamparticle.drying.simulate_drying` is; a drying not stored yet
    is computed and stored: with a warning when the campaign computed its dryings
    first (`computed_first`, the ``[shrinkage]`` drying of a case), quietly for the
    dryings a study makes of its own (the first realization that needs one computes
    it, the others read it).
    """

    directory: Path
    computed_first: bool = True

    def __call__(self, specimen: Specimen, config: DryingConfig, *, progress=None):
        drying = DryingInput(specimen, config)
        path = drying.path(self.directory)
        if path.exists():
            return load_drying(drying, path)
        log = logger.warning if self.computed_first else logger.info
        log("drying %s was not computed beforehand: computing it", drying.key)
        result = simulate_drying(specimen, config, progress=progress)
        save_drying(result, drying, path)
        return result


def compute_drying(drying: DryingInput, directory: str | Path) -> Path:
    """Compute and store the drying `drying` in `directory` unless it is there; its path."""
    path = drying.path(directory)
    if not path.exists():
        save_drying(simulate_drying(drying.specimen, drying.config), drying, path)
    return path
