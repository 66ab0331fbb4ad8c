"""Pieces shared by the lattice fracture studies: sections to models, results to files."""

from __future__ import annotations

from typing import Literal

import numpy as np

from beamparticle.config import (
    ContactConfig,
    FailureConfig,
    LatticeConfig,
    MaterialConfig,
    check_failure_law,
)
from beamparticle.geometry.specimen import Specimen
from beamparticle.io.fracture_figures import plot_force_displacement
from beamparticle.io.lattice_figures import plot_deformed
from beamparticle.lattice.calibration import BeamProperties, CalibrationTable, calibrate
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.laws import LAWS, FailureLaw
from beamparticle.lattice.model import Lattice, build_lattice
from beamparticle.lattice.stages import FractureResult
from beamparticle.sections import with_updates

#: quick runs of the lattice studies: cells this many times larger
QUICK_CELLS = 2.0

#: the failure laws a lattice study can use unless it says otherwise
FAILURE_LAWS = tuple(LAWS)

#: what a fracture run writes: everything, or its tables only (see `write_fracture_run`)
OutputFiles = Literal["all", "tables"]

__all__ = [
    "quick_cells",
    "QUICK_CELLS",
    "lattice_for_study",
    "criterion_from_config",
    "failure_law_from_config",
    "FAILURE_LAWS",
    "contact_law_from_config",
    "curve_summary",
    "write_fracture_run",
    "OutputFiles",
]


def quick_cells(config, **updates):
    """Return `config` with cells :data:`QUICK_CELLS` times larger (and the `updates`)."""
    return with_updates(
        config, {"lattice.cell_size": config.lattice.cell_size * QUICK_CELLS, **updates}
    )


def beam_properties_for_study(
    lattice_config: LatticeConfig, material_config: MaterialConfig
) -> BeamProperties:
    """Return the beam properties of a study: given in ``[lattice]``, else calibrated.

    Both ``beam_modulus`` and ``inertia_factor`` given (the section accepts both or
    neither) bypass the calibration from ``[material]``
    (:func:`~beamparticle.lattice.calibration.calibrate`).
    """
    if lattice_config.beam_modulus is not None:
        return BeamProperties(lattice_config.beam_modulus, lattice_config.inertia_factor)
    table = (
        CalibrationTable.load(lattice_config.calibration_table)
        if lattice_config.calibration_table
        else None
    )
    return calibrate(
        material_config.young_modulus,
        material_config.poisson_ratio,
        min_distance_factor=lattice_config.min_distance_factor,
        table=table,
    )


def lattice_for_study(
    specimen: Specimen,
    lattice_config: LatticeConfig,
    material_config: MaterialConfig,
    *,
    rng: np.random.Generator,
    progress=None,
) -> tuple[Lattice, BeamProperties]:
    """Return the calibrated random lattice of a study's ``[lattice]`` and ``[material]``."""
    properties = beam_properties_for_study(lattice_config, material_config)
    lattice = build_lattice(
        specimen,
        lattice_config.cell_size,
        rng=rng,
        beam_modulus=properties.beam_modulus,
        inertia_factor=properties.inertia_factor,
        min_distance_factor=lattice_config.min_distance_factor,
        progress=progress,
    )
    return lattice, properties


def criterion_from_config(
    failure: FailureConfig, n_beams: int, *, rng: np.random.Generator
) -> FailureCriterion:
    """Return the failure criterion of `failure`, with Weibull scatter if asked."""
    criterion = FailureCriterion(
        failure.critical_strain,
        failure.critical_rotation,
        failure.strain_exponent,
        failure.rotation_exponent,
    )
    return criterion.with_scatter(n_beams, failure.threshold_weibull_modulus, rng=rng)


def failure_law_from_config(
    failure: FailureConfig, *, study: str, usable: tuple[str, ...] = FAILURE_LAWS, why: str = ""
) -> FailureLaw:
    """Return the failure law of `failure` for the study `study`, which can use the laws
    named `usable` (`why`: why not the others); raise naming ``failure.law`` for another.

    Every lattice study builds its law here (its fracture energy is checked against the
    lattice when the law is put on it: :meth:`~beamparticle.lattice.laws.FailureLaw.on`).
    """
    check_failure_law(failure, study=study, usable=usable, why=why)
    return failure.to_law()


def contact_law_from_config(contact: ContactConfig) -> ContactLaw:
    return ContactLaw(
        contact.friction_coefficient,
        contact.normal_stiffness_factor,
        contact.tangential_stiffness_factor,
    )


def curve_summary(
    result: FractureResult, stage: str, *, failure_law: FailureLaw | None = None
) -> dict:
    """Return the peak force, the displacement at the peak and event counts of `stage`,
    with what the `failure_law` of the run says of it (its
    :meth:`~beamparticle.lattice.laws.FailureLaw.summary`; None: nothing).

    The peak is the largest force of the stable events (not the states an avalanche
    passes through, see :class:`~beamparticle.lattice.stages.Event`).
    """
    every = result.of_stage(stage)
    rows = every & result.stable
    force, displacement = result.force[rows], result.displacement[rows]
    peak = int(np.argmax(force)) if force.size else 0
    broken_here = int(np.count_nonzero(result.broken_stage == stage))
    return {
        "peak_force_N": float(force[peak]) if force.size else 0.0,
        "displacement_at_peak_m": float(displacement[peak]) if force.size else 0.0,
        "final_force_N": float(force[-1]) if force.size else 0.0,
        "final_displacement_m": float(displacement[-1]) if force.size else 0.0,
        "n_broken_beams": int(np.count_nonzero(~result.intact)),
        f"n_broken_{stage}": broken_here,
        "n_events": int(np.count_nonzero(every)),
        "n_curve_points": int(np.count_nonzero(rows)),
        "energy_balance_error": result.energy_balance_error,
        "released_energy_at_contact_switches_J": result.contact_released_energy,
        **({} if failure_law is None else failure_law.summary(result, every)),
        "stop_reason": str(result.stop_reason),
        "stop_detail": result.stop_detail,
        "contact_holds": result.contact_holds,
        "released_fragments": result.released_fragments,
        "released_cells": int(result.released_cells.size),
        "held_plates": ", ".join(result.held_bodies),
        "max_reaction_imbalance_N": float(
            np.abs(result.reaction[every] - result.force[every]).max(initial=0.0)
        )
        if result.reaction.size
        else 0.0,
    }


def write_fracture_run(
    run_dir,
    lattice: Lattice,
    result: FractureResult,
    stage: str,
    *,
    title: str,
    amplification: float | None,
    beam_eigenstrain=0.0,
    window=None,
    hidden_cells=None,
    xlabel: str = "mid-span displacement (mm)",
    files: OutputFiles = "all",
) -> None:
    """Write the tables and VTU snapshots of a fracture run, its curve and crack figures
    (with `files` = ``"tables"``, the tables only)."""
    result.save(
        run_dir.staging,
        lattice if files == "all" else None,
        curve_stage=stage,
        beam_eigenstrain=beam_eigenstrain,
    )
    if files == "tables":
        return
    rows = result.of_stage(stage) & result.stable
    plot_force_displacement(
        result.displacement[rows],
        result.force[rows],
        run_dir.path("force_displacement.png"),
        title=title,
        xlabel=xlabel,
    )
    u_final = result.displacement_field[: lattice.n_dofs]
    if amplification is None:
        span = max(np.ptp(lattice.positions[:, 0]), np.ptp(lattice.positions[:, 1]))
        largest = np.abs(u_final.reshape(-1, 3)[:, :2]).max()
        amplification = 0.02 * span / largest if largest > 0 else 1.0
    plot_deformed(
        lattice,
        u_final,
        run_dir.path("crack_pattern.png"),
        amplification=amplification,
        broken=~result.intact,
        hidden_cells=hidden_cells,
        title=f"{title}: cracks at the end (displacements x{amplification:.3g})",
    )
    if window is not None:
        plot_deformed(
            lattice,
            u_final,
            run_dir.path("crack_pattern_zoom.png"),
            amplification=amplification,
            broken=~result.intact,
            window=window,
            hidden_cells=hidden_cells,
            width=7.0,
            title=f"cracks near mid-span (x{amplification:.3g})",
        )
