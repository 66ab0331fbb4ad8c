"""Study ``uniaxial_tension``: a lattice specimen pulled by its end faces until it fails.

The set-up is :func:`beamparticle.lattice.tension.tension_stage`. A brittle lattice
localises a single macro-crack across the specimen; the study reports where
(``crack_position_m``, ``crack_band_width_m``, ``crack_height_coverage``).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from beamparticle.config import (
    ContactConfig,
    FailureConfig,
    LatticeConfig,
    MaterialConfig,
    Section,
    SolverConfig,
    SpecimenConfig,
    StudyConfig,
)
from beamparticle.lattice.fracture import FractureOptions, FractureSolver
from beamparticle.lattice.tension import crack_band, crack_geometry, tension_stage
from beamparticle.studies.common import (
    contact_law_from_config,
    criterion_from_config,
    curve_summary,
    failure_law_from_config,
    lattice_for_study,
    quick_cells,
    write_fracture_run,
)
from beamparticle.studies.sizes import lattice_size
from beamparticle.study import Study

__all__ = ["TensionStudyConfig", "STUDY"]


class TensionLoadingConfig(Section):
    """Imposed elongation of the specimen (m) and stopping rule."""

    max_displacement: float = Field(2e-5, gt=0, description="elongation limit (m)")
    stop_force_fraction: float = Field(
        0.05, ge=0, lt=1, description="stop when force < fraction x peak"
    )
    max_events: int = Field(200_000, gt=0)


class TensionStudyConfig(StudyConfig):
    specimen: SpecimenConfig = Field(
        default_factory=lambda: SpecimenConfig(length=0.1, height=0.05, thickness=0.1)
    )
    lattice: LatticeConfig = Field(default_factory=LatticeConfig)
    material: MaterialConfig = Field(default_factory=MaterialConfig)
    failure: FailureConfig = Field(default_factory=FailureConfig)
    contact: ContactConfig = Field(default_factory=ContactConfig)
    loading: TensionLoadingConfig = Field(default_factory=TensionLoadingConfig)
    solver: SolverConfig = Field(default_factory=SolverConfig)

    unused_keys: ClassVar[dict[str, str]] = {
        "material.density": "the tension test does not weigh the specimen"
    }


def run(config: TensionStudyConfig, run_dir, *, progress) -> dict:
    rng = np.random.default_rng(config.seed)
    lattice, properties = lattice_for_study(
        config.specimen.to_specimen(), config.lattice, config.material, rng=rng, progress=progress
    )
    criterion = criterion_from_config(config.failure, lattice.n_beams, rng=rng)
    failure_law = failure_law_from_config(config.failure, study=config.study)
    solver = FractureSolver(
        lattice,
        criterion,
        contact_law_from_config(config.contact),
        failure_law=failure_law,
        options=FractureOptions(
            backend=config.solver.backend, max_events=config.loading.max_events
        ),
        progress=progress,
    )
    loading = config.loading
    stage = tension_stage(
        lattice, loading.max_displacement, stop_force_fraction=loading.stop_force_fraction
    )
    result = solver.run([stage])
    write_fracture_run(
        run_dir,
        lattice,
        result,
        "tension",
        title="uniaxial tension",
        amplification=None,
        xlabel="elongation (mm)",
    )
    position, width, coverage = crack_band(lattice, result)
    summary = curve_summary(result, "tension", failure_law=failure_law)
    area = config.specimen.height * config.specimen.thickness
    removed = ~result.intact
    crack = crack_geometry(lattice, removed, config.specimen.height)
    summary.update(
        {
            "tensile_strength_Pa": summary["peak_force_N"] / area,
            "crack_position_m": position,
            "crack_band_width_m": width,
            "crack_height_coverage": coverage,
            # the crack's geometry: the facets of the removed beams over the section,
            # their projection on the section (above 1: the crack branches or doubles)
            # and the ratio of the two (the crack's tortuosity)
            "crack_facets_over_section": crack.facets_over_section,
            "crack_projected_over_section": crack.projected_over_section,
            "crack_tortuosity": crack.tortuosity,
            "n_cells": lattice.n_cells,
            "n_beams": lattice.n_beams,
            "beam_modulus": properties.beam_modulus,
            "inertia_factor": properties.inertia_factor,
        }
    )
    if failure_law.fracture_energy is not None:
        # the energy the beams dissipated over G_F times the section the crack cuts: the
        # tortuosity factor of the energy (crack_facets_over_section that of the geometry)
        section = failure_law.fracture_energy * area
        summary["dissipation_over_gf_section"] = result.beam_dissipated_energy / section
        # where it lies: in the beams removed (the crack) and in those that only softened
        each = result.beam_dissipated_each
        summary["dissipation_in_crack_over_gf_section"] = float(each[removed].sum() / section)
        summary["dissipation_beside_crack_over_gf_section"] = float(each[~removed].sum() / section)
    return summary


STUDY = Study(
    "uniaxial_tension",
    TensionStudyConfig,
    run,
    "a lattice specimen pulled by its end faces until a macro-crack forms",
    quick=quick_cells,
    size=lattice_size,
)
