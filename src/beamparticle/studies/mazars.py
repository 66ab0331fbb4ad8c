"""Continuum studies with Mazars damage: material point, three-point bending, drying damage.

``mazars_uniaxial``
    one point in uniaxial tension or compression to ``loading.max_strain``:
    ``stress_strain.csv`` (``strain``, ``stress_Pa``, ``damage``, ``lateral_strain``).
``mazars_bending``
    three-point bending as in the lattice study (same ``[specimen]`` and
    ``[bending]``), optionally after a ``[shrinkage]`` field: ``force_displacement.csv``
    (``displacement_m``, ``force_N``, ...), damage maps (PNG, VTU).
``drying_damage``
    the damage left by a ``[shrinkage]`` field alone (the reference study's Figure 4):
    ``damage.png``, ``damage.vtu``, ``damage_profile.csv``.
"""

from __future__ import annotations

import logging
from dataclasses import replace
from typing import ClassVar

import numpy as np
from pydantic import Field, model_validator

from beamparticle.config import (
    BendingConfig,
    MaterialConfig,
    ShrinkageConfig,
    SpecimenConfig,
    StudyConfig,
    check_bending_fits,
    check_shrinkage_sections,
)
from beamparticle.continuum.bending import ContinuumBendingLoading, run_continuum_bending
from beamparticle.continuum.bending_setup import continuum_bending_setup
from beamparticle.continuum.config import (
    ContinuumBendingLoadingConfig,
    ContinuumBendingMeshConfig,
    ContinuumMeshConfig,
    ContinuumSolverConfig,
    MazarsConfig,
    UniaxialLoadingConfig,
)
from beamparticle.continuum.drying_damage import run_drying_damage
from beamparticle.continuum.linear import ElasticExteriorLU
from beamparticle.continuum.mazars import MazarsLaw
from beamparticle.continuum.regularisation import (
    CrackBand,
    LocalSoftening,
    reference_band_width,
)
from beamparticle.continuum.regularisation import (
    band_scale as crack_band_scale,  # (band_scale is the uniaxial study's result key)
)
from beamparticle.continuum.uniaxial import uniaxial_test
from beamparticle.drying import DryingConfig
from beamparticle.errors import InputError, invalid
from beamparticle.sections import with_updates
from beamparticle.studies.shrinkage import quick_drying, study_shrinkage
from beamparticle.studies.sizes import with_drying
from beamparticle.study import ProblemSize, Study

__all__ = [
    "UniaxialStudyConfig",
    "BendingStudyConfig",
    "DryingDamageStudyConfig",
    "UNIAXIAL",
    "BENDING",
    "DRYING_DAMAGE",
]

logger = logging.getLogger(__name__)

#: Quick runs (CI) use elements this many times larger, and fewer steps.
QUICK_COARSENING = 2.0


def mazars_law(material: MaterialConfig, mazars: MazarsConfig) -> MazarsLaw:
    """Return the law of the ``[material]`` and ``[mazars]`` sections."""
    return MazarsLaw(
        young_modulus=material.young_modulus,
        poisson_ratio=material.poisson_ratio,
        damage_threshold=mazars.damage_threshold,
        tension_a=mazars.tension_a,
        tension_b=mazars.tension_b,
        compression_a=mazars.compression_a,
        compression_b=mazars.compression_b,
        beta=mazars.beta,
    )


def regularisation_for(mazars: MazarsConfig, corners):
    """Return the crack band (if ``fracture_energy`` is set) or local softening.

    `corners` (e, q, 4, 2) are the element corners of every quadrature point.
    """
    if mazars.fracture_energy is None:
        return LocalSoftening()
    return CrackBand(fracture_energy=mazars.fracture_energy, corners=corners)


class UniaxialStudyConfig(StudyConfig):
    """``mazars_uniaxial``: ``[material]``, ``[mazars]``, ``[loading]``."""

    material: MaterialConfig = Field(default_factory=MaterialConfig)
    mazars: MazarsConfig = Field(default_factory=MazarsConfig)
    loading: UniaxialLoadingConfig = Field(default_factory=UniaxialLoadingConfig)

    unused_keys: ClassVar[dict[str, str]] = {"material.density": "a material point has no weight"}

    @model_validator(mode="after")
    def _band_needs_energy(self) -> UniaxialStudyConfig:
        has_energy = self.mazars.fracture_energy is not None
        if self.loading.band_width is not None and not has_energy:
            raise invalid("loading.band_width", "mazars.fracture_energy to be set", None)
        if has_energy and self.loading.band_width is None:
            raise invalid(
                "loading.band_width",
                "the element width (m) whose crack band law to test, with fracture_energy",
                None,
            )
        if has_energy:
            _check_band(self.material, self.mazars, self.loading.band_width, "loading.band_width")
        return self


def _check_band(material, mazars, width: float, key: str) -> None:
    """Raise naming `key` if elements of `width` are too wide for the crack band."""
    law = mazars_law(material, mazars)
    reference = reference_band_width(law, mazars.fracture_energy)
    if width > reference:
        raise invalid(
            key,
            f"at most G_f / g_ref = {reference:.4g} m (the width of the local law's energy; "
            "raise fracture_energy or tension_b, or refine)",
            width,
        )


def quick_uniaxial(config: UniaxialStudyConfig) -> UniaxialStudyConfig:
    """At most 50 strain steps."""
    return with_updates(config, {"loading.steps": min(config.loading.steps, 50)})


def run_uniaxial(config: UniaxialStudyConfig, run_dir, *, progress) -> dict:
    """Run the material-point test and write ``stress_strain.csv``."""
    law = mazars_law(config.material, config.mazars)
    loading = config.loading
    steps = loading.steps
    sign = 1.0 if loading.mode == "tension" else -1.0
    strain = sign * np.linspace(0.0, loading.max_strain, steps + 1)
    band_scale = 1.0
    if config.mazars.fracture_energy is not None:
        band_scale = float(
            crack_band_scale(law, config.mazars.fracture_energy, loading.band_width)
        )
    task = progress.start("material point", 1)
    result = uniaxial_test(law, strain, band_scale=band_scale, mode=loading.mode)
    task.advance(1)
    task.close()
    result.save(run_dir.staging)
    return {**result.summary(), "band_scale": band_scale}


UNIAXIAL = Study(
    "mazars_uniaxial",
    UniaxialStudyConfig,
    run_uniaxial,
    "Mazars damage law at one point: uniaxial tension or compression",
    quick=quick_uniaxial,
)


def _check_mesh(config) -> None:
    """Raise naming the mesh key if elements are too large."""
    specimen, mesh = config.specimen, config.mesh
    if mesh.element_size > specimen.height / 4:
        raise invalid(
            "mesh.element_size",
            f"at most a quarter of the height ({specimen.height / 4:g} m)",
            mesh.element_size,
        )
    if config.mazars.fracture_energy is not None:
        # The widest element across any crack is at most its diagonal.
        diagonal = float(np.hypot(mesh.coarse_element_size, mesh.element_size))
        _check_band(config.material, config.mazars, diagonal, "mesh.coarse_element_size")


class BendingStudyConfig(StudyConfig):
    """``mazars_bending``: the lattice study's set-up, Mazars' law, optional shrinkage."""

    specimen: SpecimenConfig = Field(default_factory=SpecimenConfig)
    material: MaterialConfig = Field(default_factory=MaterialConfig)
    mazars: MazarsConfig = Field(default_factory=lambda: MazarsConfig(fracture_energy=100.0))
    bending: BendingConfig = Field(default_factory=BendingConfig)
    shrinkage: ShrinkageConfig = Field(default_factory=ShrinkageConfig)
    drying: DryingConfig | None = None
    mesh: ContinuumBendingMeshConfig = Field(default_factory=ContinuumBendingMeshConfig)
    solver: ContinuumSolverConfig = Field(default_factory=ContinuumSolverConfig)
    loading: ContinuumBendingLoadingConfig = Field(default_factory=ContinuumBendingLoadingConfig)

    @model_validator(mode="after")
    def _set_up_fits(self) -> BendingStudyConfig:
        check_bending_fits(self.specimen, self.bending)
        check_shrinkage_sections(self.shrinkage, self.drying)
        _check_mesh(self)
        return self


def _solver_options(config, setup):
    """Return the Newton options, with the condensed exterior if asked."""
    options = config.solver.solver_options()
    width = config.solver.condensed_width
    if width <= 0:
        return options
    centroid = setup.discretisation.corners.mean(axis=1)
    specimen = config.specimen
    crack = specimen.notch_centre if specimen.has_notch else specimen.length / 2
    zone = (np.abs(centroid[:, 0] - crack) < width / 2) | (
        np.abs(centroid[:, 0] - specimen.length / 2) < width / 2
    )
    return replace(options, linear_solver=ElasticExteriorLU(zone))


def mesh_sizes(config):
    """Return the mesh sizes; the refined zone covers where the crack may form.

    About a notch, 0.1 m; without one, the middle third of the span, where the moment
    exceeds two thirds of its peak: a crack of a shrunk beam forms where the mesh is
    coarsest within the high-moment region (its elements soften the most steeply), so
    the fine zone and the crack-opening gauge must cover that region.
    """
    bending = getattr(config, "bending", None)
    default = 0.1 if config.specimen.has_notch or bending is None else bending.span / 3
    return config.mesh.sizes(refined_width=default)


def _quick_mesh(config) -> dict:
    """The updates of the mesh sizes of a quick run."""
    return {
        "mesh.element_size": config.mesh.element_size * QUICK_COARSENING,
        "mesh.coarse_element_size": config.mesh.coarse_element_size * QUICK_COARSENING,
    }


def quick_bending(config: BendingStudyConfig) -> BendingStudyConfig:
    """Elements twice as large, at most 120 steps to a force of 0.3 of the peak, a quick
    drying."""
    loading = config.loading
    return with_updates(
        config,
        {
            **_quick_mesh(config),
            "loading.stop_force_fraction": max(loading.stop_force_fraction, 0.3),
            "loading.max_steps": min(loading.max_steps, 120),
            **quick_drying(config),
        },
    )


def _regularisation(config, discretisation):
    corners = np.broadcast_to(
        discretisation.corners[:, None], (*discretisation.weights.shape, 4, 2)
    )
    return regularisation_for(config.mazars, corners)


def run_mazars_bending(
    config: BendingStudyConfig, run_dir, *, progress, drying_solver=None
) -> dict:
    """Run three-point bending (after the shrinkage, if any) and write its files."""
    law = mazars_law(config.material, config.mazars)
    specimen = config.specimen.to_specimen()
    setup = continuum_bending_setup(specimen, config.bending.to_layout(), mesh_sizes(config))
    if config.mazars.fracture_energy is None:
        logger.warning("no mazars.fracture_energy: local softening, results depend on the mesh")
    loading = config.loading
    shrinkage = study_shrinkage(
        config.shrinkage,
        specimen.without_notch(),
        config.drying,
        run_dir=run_dir,
        progress=progress,
        drying_solver=drying_solver,
    )
    result = run_continuum_bending(
        setup,
        law,
        regularisation=_regularisation(config, setup.discretisation),
        shrinkage=shrinkage,
        loading=ContinuumBendingLoading(
            control=loading.control,
            max_displacement=loading.max_displacement,
            stop_force_fraction=loading.stop_force_fraction,
            max_steps=loading.max_steps,
            step_fraction=loading.step_fraction,
            max_step_factor=loading.max_step_factor,
            force_resolution=loading.force_resolution,
            shrinkage_increments=config.shrinkage.increments,
            notch_after_shrinkage=config.shrinkage.notch == "after",
        ),
        creep_coefficient=config.shrinkage.creep_coefficient,
        density=config.material.density,
        centre_damage=config.mesh.centre_damage,
        max_damage=config.solver.max_damage,
        options=_solver_options(config, setup),
        progress=progress,
    )
    _warn_if_crack_outside_gauge(setup, result)
    result.save(run_dir.staging)
    return result.summary()


def _warn_if_crack_outside_gauge(setup, result) -> None:
    """Log a warning when most of the bending dissipation lies outside the gauge."""
    x = setup.discretisation.mesh.p[0]
    left, right = sorted(x[list(setup.opening_pair)])
    centroid = setup.discretisation.corners.mean(axis=1)[:, 0]
    inside = (centroid > left) & (centroid < right)
    total = result.dissipation.sum()
    if total > 0 and result.dissipation[~inside].sum() > 0.5 * total:
        logger.warning(
            "most of the damage grew outside the crack-opening gauge (x in [%.3f, %.3f] m): "
            "widen mesh.refined_width so that the gauge covers the crack",
            left,
            right,
        )


def continuum_size(config) -> ProblemSize:
    """About the elements of the study's mesh: fine over the refined zone, coarse beyond."""
    mesh, specimen = config.mesh, config.specimen
    refined = min(mesh_sizes(config).refined_width, specimen.length)
    columns = refined / mesh.element_size + specimen.length / mesh.coarse_element_size
    return ProblemSize(
        elements=columns * specimen.height / mesh.element_size, element_key="mesh.element_size"
    )


BENDING = Study(
    "mazars_bending",
    BendingStudyConfig,
    run_mazars_bending,
    "three-point bending with Mazars damage (FE), after an optional shrinkage field",
    quick=quick_bending,
    size=lambda config: with_drying(continuum_size(config), config),
)


class DryingDamageStudyConfig(StudyConfig):
    """``drying_damage``: damage left by a shrinkage field on the beam at rest."""

    unused_keys: ClassVar[dict[str, str]] = {"material.density": "the beam at rest is not weighed"}

    specimen: SpecimenConfig = Field(default_factory=SpecimenConfig)
    material: MaterialConfig = Field(default_factory=MaterialConfig)
    mazars: MazarsConfig = Field(default_factory=lambda: MazarsConfig(fracture_energy=100.0))
    shrinkage: ShrinkageConfig = Field(
        default_factory=lambda: ShrinkageConfig(
            source="profile", surface_strain=-6.9e-4, penetration_depth=0.01
        )
    )
    mesh: ContinuumMeshConfig = Field(
        default_factory=lambda: ContinuumMeshConfig(refined_width=10.0)
    )
    drying: DryingConfig | None = None
    solver: ContinuumSolverConfig = Field(default_factory=ContinuumSolverConfig)

    @model_validator(mode="after")
    def _needs_shrinkage(self) -> DryingDamageStudyConfig:
        if self.shrinkage.source == "none":
            raise invalid(
                "shrinkage.source", "a shrinkage field ('uniform', 'profile' or 'drying')", "none"
            )
        check_shrinkage_sections(self.shrinkage, self.drying)
        _check_mesh(self)
        return self


def quick_drying_damage(config: DryingDamageStudyConfig) -> DryingDamageStudyConfig:
    """Elements twice as large, at most 10 shrinkage increments, a quick drying."""
    return with_updates(
        config,
        {
            **_quick_mesh(config),
            "shrinkage.increments": min(config.shrinkage.increments, 10),
            **quick_drying(config),
        },
    )


def run_drying(config: DryingDamageStudyConfig, run_dir, *, progress, drying_solver=None) -> dict:
    """Ramp the shrinkage field up and write the damage it leaves."""
    law = mazars_law(config.material, config.mazars)
    specimen = config.specimen.to_specimen()
    shrinkage = study_shrinkage(
        config.shrinkage,
        specimen.without_notch(),
        config.drying,
        run_dir=run_dir,
        progress=progress,
        drying_solver=drying_solver,
    )
    if shrinkage is None:  # pragma: no cover - excluded by the validator
        raise InputError("expected a shrinkage field", key="shrinkage.source")
    options = config.solver.solver_options()
    result = run_drying_damage(
        specimen,
        law,
        shrinkage,
        sizes=mesh_sizes(config),
        regularisation_for=lambda discretisation: _regularisation(config, discretisation),
        increments=config.shrinkage.increments,
        max_damage=config.solver.max_damage,
        creep_coefficient=config.shrinkage.creep_coefficient,
        options=options,
        progress=progress,
    )
    result.save(run_dir.staging)
    return result.summary()


DRYING_DAMAGE = Study(
    "drying_damage",
    DryingDamageStudyConfig,
    run_drying,
    "damage left by a shrinkage field alone (Mazars FE; the reference study's Figure 4)",
    quick=quick_drying_damage,
    size=lambda config: with_drying(continuum_size(config), config),
)
