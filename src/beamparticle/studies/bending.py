"""Study ``three_point_bending``: the lattice beam in three-point bending, after shrinkage.

The glue from the study file to :mod:`beamparticle.lattice.bending` (the set-up, its
stages and their order are documented there): the lattice of the unnotched rectangle,
the shrinkage field of ``[shrinkage]`` at its seeds, the test, and the files. Besides
the curve and the crack patterns, every run reports its diagnostics: for the breaks of
each stage, which term of the criterion dominated and whether the beam was in tension
or compression (summary keys ``breaks_<stage>_...``; columns ``dominant_term`` and
``axial_state`` of ``events.csv``), and after a shrinkage stage the drying cracks of
each dried face (``drying_cracks.csv``: one row per crack; summary keys
``drying_cracks_<face>_...``: count, mean spacing, depth, mean opening).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from beamparticle.config import (
    BendingConfig,
    ContactConfig,
    FailureConfig,
    LatticeConfig,
    MaterialConfig,
    Section,
    ShrinkageConfig,
    SolverConfig,
    SpecimenConfig,
    StudyConfig,
    check_bending_fits,
    check_shrinkage_sections,
)
from beamparticle.coupling.shrinkage import beam_eigenstrain
from beamparticle.drying import DryingConfig
from beamparticle.errors import ComputationError, invalid
from beamparticle.io import write_csv
from beamparticle.lattice.bending import LatticeBendingLoading, run_lattice_bending
from beamparticle.lattice.cracks import (
    closed_fraction,
    cracks_at_faces,
    extending_fraction,
    face_cracks,
)
from beamparticle.lattice.fracture import FractureOptions
from beamparticle.studies.common import (
    QUICK_CELLS,
    OutputFiles,
    contact_law_from_config,
    criterion_from_config,
    curve_summary,
    failure_law_from_config,
    lattice_for_study,
    quick_cells,
    write_fracture_run,
)
from beamparticle.studies.shrinkage import quick_drying, study_shrinkage
from beamparticle.studies.sizes import lattice_size, with_drying
from beamparticle.study import Study

__all__ = ["BendingLoadingConfig", "BendingStudyConfig", "STUDY", "quick"]


class BendingLoadingConfig(Section):
    """Control and limits of the lattice bending test (m)."""

    max_displacement: float = Field(6e-4, gt=0, description="mid-span displacement limit (m)")
    control: Literal["auto", "displacement", "crack_opening"] = "auto"
    max_crack_opening: float = Field(2e-3, gt=0, description="crack mouth opening limit (m)")
    stop_force_fraction: float = Field(
        0.1, ge=0, lt=1, description="stop when force < fraction x peak"
    )
    max_events: int = Field(200_000, gt=0, description="safety limit on events")

    def to_loading(self) -> LatticeBendingLoading:
        return LatticeBendingLoading(
            control=self.control,
            max_displacement=self.max_displacement,
            max_crack_opening=self.max_crack_opening,
            stop_force_fraction=self.stop_force_fraction,
        )


class BendingOutputConfig(Section):
    """What a run writes, and the displacement amplification of its crack pattern."""

    amplification: float | None = Field(
        None, gt=0, description="displacement amplification of the crack figures (auto if None)"
    )
    files: OutputFiles = Field(
        "all",
        description="all: tables, VTU snapshots, figures and the drying's files; tables: "
        "the CSV tables and summary.json only (a campaign's meshes after its first)",
    )


class BendingStudyConfig(StudyConfig):
    specimen: SpecimenConfig = Field(default_factory=SpecimenConfig)
    lattice: LatticeConfig = Field(default_factory=LatticeConfig)
    material: MaterialConfig = Field(default_factory=MaterialConfig)
    failure: FailureConfig = Field(default_factory=FailureConfig)
    contact: ContactConfig = Field(default_factory=ContactConfig)
    bending: BendingConfig = Field(default_factory=BendingConfig)
    loading: BendingLoadingConfig = Field(default_factory=BendingLoadingConfig)
    shrinkage: ShrinkageConfig = Field(default_factory=ShrinkageConfig)
    drying: DryingConfig | None = None
    solver: SolverConfig = Field(default_factory=SolverConfig)
    output: BendingOutputConfig = Field(default_factory=BendingOutputConfig)

    @model_validator(mode="after")
    def _set_up_fits(self) -> BendingStudyConfig:
        check_bending_fits(self.specimen, self.bending)
        if self.loading.control == "crack_opening" and not self.specimen.has_notch:
            raise invalid(
                "loading.control",
                "'displacement' or 'auto' for an unnotched beam",
                self.loading.control,
            )
        check_shrinkage_sections(self.shrinkage, self.drying)
        return self


def quick(config: BendingStudyConfig) -> BendingStudyConfig:
    """Cells twice as large, plates as wide in cells (twice as wide), a coarser drying."""
    wider = {"bending.plate_width": config.bending.plate_width * QUICK_CELLS}
    return quick_cells(config, **wider, **quick_drying(config))


def run(
    config: BendingStudyConfig, run_dir, *, progress, drying_solver=None, stage_checkpoints=None
) -> dict:
    """Build the lattice, run shrinkage and bending, write curves, patterns and VTU.

    `stage_checkpoints` (a :class:`~beamparticle.lattice.bending.StageCheckpoints`)
    shares the shrinkage stage with the runs of the same mesh and drying.
    """
    rng = np.random.default_rng(config.seed)
    specimen = config.specimen.to_specimen()
    unnotched = specimen.without_notch()
    lattice, properties = lattice_for_study(
        unnotched, config.lattice, config.material, rng=rng, progress=progress
    )
    criterion = criterion_from_config(config.failure, lattice.n_beams, rng=rng)
    failure_law = failure_law_from_config(config.failure, study=config.study)
    field = study_shrinkage(
        config.shrinkage,
        unnotched,
        config.drying,
        run_dir=run_dir if config.output.files == "all" else None,
        progress=progress,
        drying_solver=drying_solver,
    )
    eigenstrain = None if field is None else beam_eigenstrain(lattice, field(lattice.positions))
    result, setup = run_lattice_bending(
        lattice,
        specimen,
        config.bending.to_layout(),
        config.loading.to_loading(),
        criterion,
        contact_law_from_config(config.contact),
        beam_eigenstrain=eigenstrain,
        notch_before=config.shrinkage.notch == "before",
        creep_coefficient=config.shrinkage.creep_coefficient,
        support_friction=config.contact.support_friction,
        density=config.material.density,
        plates=config.bending.plates,
        failure_law=failure_law,
        options=FractureOptions(
            backend=config.solver.backend, max_events=config.loading.max_events
        ),
        progress=progress,
        checkpoints=stage_checkpoints,
    )
    if np.count_nonzero(result.of_stage("bending")) <= 1:
        # a run that stopped before its test (or at its first state) has no curve: a
        # failed experiment, not a 0 N one
        raise ComputationError(
            f"the bending test never started: {result.stop_reason}: {result.stop_detail}"
        )
    middle, height = specimen.length / 2, specimen.height
    title = (
        ("notched " if specimen.has_notch else "")
        + "three-point bending"
        + (" after shrinkage" if eigenstrain is not None else "")
    )
    write_fracture_run(
        run_dir,
        lattice,
        result,
        "bending",
        title=title,
        amplification=config.output.amplification,
        beam_eigenstrain=0.0 if eigenstrain is None else eigenstrain,
        window=(middle - 1.5 * height, 0, middle + 1.5 * height, height),
        hidden_cells=setup.notch_cells,
        files=config.output.files,
    )
    summary = curve_summary(result, "bending", failure_law=failure_law)
    for stage in ("shrinkage", "notch", "resting", "bending"):
        summary.update(result.break_diagnostics(stage))
    if "shrinkage" in result.stage_ends:
        summary.update(_drying_cracks(run_dir, config, lattice, result, eigenstrain))
    summary.update(
        {
            "n_broken_shrinkage": int(np.count_nonzero(result.broken_stage == "shrinkage")),
            "n_broken_notch": int(np.count_nonzero(result.broken_stage == "notch")),
            "n_broken_resting": int(np.count_nonzero(result.broken_stage == "resting")),
            "self_weight_N": setup.weight,
            # the support reactions balance the load and the weight (plates that push)
            "max_reaction_imbalance_N": float(
                np.abs(result.reaction - result.force - setup.weight)[
                    result.of_stage("bending")
                ].max()
            ),
            "control": config.loading.to_loading().control_for(setup.mouth_cells is not None),
            "n_cells": lattice.n_cells,
            "n_beams": lattice.n_beams,
            "cell_size": config.lattice.cell_size,
            "beam_modulus": properties.beam_modulus,
            "inertia_factor": properties.inertia_factor,
            "n_solves": result.n_solves,
            "n_factorizations": result.n_factorizations,
            "n_notch_cells_removed": int(setup.notch_cells.size),
        }
    )
    if specimen.has_notch:
        summary["work_of_fracture_J_per_m2"] = work_of_fracture(result, specimen)
    return summary


def work_of_fracture(result, specimen) -> float:
    """The external work of the test over the ligament area (J/m^2), RILEM's ``G_F``.

    The work of the plate force and of the weight from the start of the bending stage
    to its end (its stop: a force fraction of the peak, or the displacement limit),
    over ``(height - notch_depth) thickness``.
    """
    work = result.work_external[result.of_stage("bending")]
    ligament = (specimen.height - specimen.notch_depth) * specimen.thickness
    return float(work[-1] - work[0]) / ligament


#: depth (m) of the skin of a face whose beams' failure index the diagnostics report
SKIN_DEPTH = 0.01
#: bending breaks whose link to the drying cracks the diagnostics report
FIRST_BREAKS = 20


def _drying_cracks(run_dir, config, lattice, result, eigenstrain) -> dict:
    """Write ``drying_cracks.csv`` (the cracks after shrinkage) and return their summary,
    with what the test does to them: the failure index of the skins at the start of the
    test, how many drying-crack points are closed then and at the peak, and how many of
    the first bending breaks extend a drying crack."""
    end = result.stage_ends["shrinkage"]
    faces = _dried_faces(config)
    dried = np.flatnonzero(~end.intact)
    table = face_cracks(lattice, dried, end.u, faces=faces, beam_eigenstrain=eigenstrain)
    write_csv(run_dir.path("drying_cracks.csv"), table.columns())
    summary = table.summary(faces)
    start = result.stage_ends.get("resting")
    peak = result.peak_states.get("bending")
    by_face = cracks_at_faces(lattice, dried, faces)
    for face in ("bottom", "top"):
        if start is not None:
            summary.update(_skin_index(lattice, start, face))
        if face in by_face:
            for name, state in (("start", start), ("peak", peak)):
                if state is not None:
                    key = f"drying_cracks_{face}_closed_fraction_at_test_{name}"
                    summary[key] = closed_fraction(state.facet_status, by_face[face])
    bending = result.broken_order[result.broken_stage == "bending"][:FIRST_BREAKS]
    summary[f"first_{FIRST_BREAKS}_bending_breaks_extending_drying_cracks"] = extending_fraction(
        lattice, dried, bending
    )
    return summary


def _skin_index(lattice, state, face: str) -> dict:
    """The failure index of the intact beams within SKIN_DEPTH of `face` (mean, shares)."""
    y = lattice.positions[lattice.beam_cells, 1].mean(axis=1)
    xmin, ymin, xmax, ymax = lattice.specimen.bounds
    depth = y - ymin if face == "bottom" else ymax - y
    skin = (depth < SKIN_DEPTH) & state.intact
    index = state.failure_index[skin]
    key = f"test_start_failure_index_{face}_skin"
    return {
        f"{key}_mean": float(index.mean()) if index.size else 0.0,
        f"{key}_above_0_8": float(np.mean(index >= 0.8)) if index.size else 0.0,
        f"{key}_above_0_9": float(np.mean(index >= 0.9)) if index.size else 0.0,
    }


def _dried_faces(config) -> tuple[str, ...]:
    """The faces that dry under the ``[shrinkage]`` source (all four for a uniform one)."""
    source = config.shrinkage.source
    if source == "drying":
        return tuple((config.drying or DryingConfig()).drying_faces)
    if source == "profile":
        return tuple(config.shrinkage.drying_faces)
    return ("bottom", "top", "left", "right")


STUDY = Study(
    "three_point_bending",
    BendingStudyConfig,
    run,
    "three-point bending of a lattice beam, optionally after shrinkage",
    quick=quick,
    size=lambda config: with_drying(lattice_size(config), config),
    shares_stages=True,
)
