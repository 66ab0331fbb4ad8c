"""Study file sections of the continuum (Mazars) studies.

``[mazars]`` the law, ``[mesh]`` the finite element sizes, ``[solver]`` the Newton
iterations, and the ``[loading]`` sections of the uniaxial and bending studies (the
``[shrinkage]`` section is shared with the lattice studies:
:mod:`beamparticle.coupling.shrinkage`). Values in SI units; the defaults are the
typical values of Mazars' law for concrete documented, with their sources, in
docs/continuum.md.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from beamparticle.continuum.equilibrium import (
    ContinuumSolverOptions,
    Integration,
    SecantStiffness,
    TangentStiffness,
)
from beamparticle.continuum.mesh import MeshSizes
from beamparticle.errors import invalid
from beamparticle.sections import Section

__all__ = [
    "MazarsConfig",
    "ContinuumMeshConfig",
    "ContinuumBendingMeshConfig",
    "ContinuumSolverConfig",
    "UniaxialLoadingConfig",
    "ContinuumBendingLoadingConfig",
]


class MazarsConfig(Section):
    """Mazars' damage law; `fracture_energy` switches on the crack band (tension)."""

    damage_threshold: float = Field(
        1.0e-4, gt=0, lt=0.01, description="kappa_0, equivalent strain at damage onset (-)"
    )
    tension_a: float = Field(1.0, ge=0, le=1, description="A_t (-), 1 = no residual stress")
    tension_b: float = Field(
        10000.0, gt=0, description="B_t (-) of the local law (the crack band stretches it)"
    )
    compression_a: float = Field(1.2, gt=0, description="A_c (-)")
    compression_b: float = Field(1500.0, gt=0, description="B_c (-)")
    beta: float = Field(1.06, gt=0, description="exponent of the weights alpha^beta (-)")
    fracture_energy: float | None = Field(
        None, gt=0, description="G_f (N/m): crack band regularisation of the tensile branch"
    )

    @model_validator(mode="after")
    def _crack_band_needs_full_softening(self) -> MazarsConfig:
        if self.fracture_energy is not None and self.tension_a != 1.0:
            raise invalid(
                "tension_a",
                "1 when fracture_energy is set (a residual stress dissipates without bound)",
                self.tension_a,
            )
        return self


class ContinuumMeshConfig(Section):
    """Finite element sizes (m): fine in a zone around mid-span, coarser outside."""

    element_size: float = Field(0.002, gt=0, description="element size in the refined zone (m)")
    coarse_element_size: float = Field(0.01, gt=0, description="largest element size (m)")
    refined_width: float | None = Field(
        None,
        ge=0,
        description="width of the refined zone (m); default 0.1 m about a notch, else a "
        "third of the span (where a crack may form)",
    )
    grading: float = Field(0.3, gt=0, description="growth of the element size per m (-)")

    @model_validator(mode="after")
    def _coarse_not_finer(self) -> ContinuumMeshConfig:
        if self.coarse_element_size < self.element_size:
            raise invalid(
                "coarse_element_size",
                f"at least element_size = {self.element_size} m",
                self.coarse_element_size,
            )
        return self

    def sizes(self, *, refined_width: float = 0.1) -> MeshSizes:
        """Return the mesh sizes; `refined_width` (m) is used when the section gives none."""
        return MeshSizes(
            element_size=self.element_size,
            coarse_element_size=self.coarse_element_size,
            refined_width=refined_width if self.refined_width is None else self.refined_width,
            grading=self.grading,
        )


class ContinuumBendingMeshConfig(ContinuumMeshConfig):
    """The mesh of a bending beam, and the imperfection that places its crack."""

    centre_damage: float = Field(
        0.01,
        ge=0,
        lt=0.5,
        description="initial damage of the centre column of an unnotched beam (-), where "
        "its crack localises; 0: none (the diffuse damage of the symmetric beam then "
        "bifurcates near its peak and Newton fails there)",
    )


class ContinuumSolverConfig(Section):
    """Newton iterations: tolerance, iterations per step, matrix, damage bound."""

    stiffness: Literal["tangent", "secant"] = Field(
        "tangent", description="iteration matrix: consistent tangent or secant (1 - D) C"
    )
    tolerance: float = Field(1e-6, gt=0, lt=0.1, description="relative residual at convergence")
    max_iterations: int = Field(25, ge=2, le=1000, description="Newton iterations per step")
    line_search: bool = Field(True, description="damp iterations that do not reduce the residual")
    max_damage: float = Field(
        0.999999, gt=0, lt=1, description="upper bound of D (keeps a residual stiffness)"
    )
    shrinkage_integration: Literal["implex", "newton"] = Field(
        "implex",
        description="shrinkage stages: IMPL-EX (one linear solve per step, robust where "
        "the damaged border stops being unique) or Newton iterations",
    )
    stalled_tolerance: float = Field(
        1e-5,
        gt=0,
        lt=0.1,
        description="relative residual at which a step whose Newton iterations stall is "
        "accepted (the law's loading/unloading kinks); equal to tolerance: never",
    )
    condensed_width: float = Field(
        0.08,
        ge=0,
        description="width (m) of the zone at mid-span factorised at each iteration; the "
        "elements outside are condensed while they stay elastic (0: whole matrix)",
    )

    @model_validator(mode="after")
    def _stall_not_tighter(self) -> ContinuumSolverConfig:
        if self.stalled_tolerance < self.tolerance:
            raise invalid(
                "stalled_tolerance",
                f"at least tolerance = {self.tolerance:g}",
                self.stalled_tolerance,
            )
        return self

    def solver_options(self) -> ContinuumSolverOptions:
        """Return the solver options of the section (the linear solver is the direct LU).

        Load-factor paths (shrinkage, notch cut) are IMPL-EX steps with
        ``shrinkage_integration = "implex"``; Newton steps otherwise, IMPL-EX taking over
        where Newton fails.
        """
        stiffness = TangentStiffness() if self.stiffness == "tangent" else SecantStiffness()
        integration = (
            Integration.IMPLEX_LOAD_FACTOR
            if self.shrinkage_integration == "implex"
            else Integration.NEWTON_THEN_IMPLEX
        )
        return ContinuumSolverOptions(
            tolerance=self.tolerance,
            max_iterations=self.max_iterations,
            line_search=self.line_search,
            stiffness=stiffness,
            integration=integration,
            stalled_tolerance=self.stalled_tolerance,
        )


class UniaxialLoadingConfig(Section):
    """Homogeneous uniaxial stress test, strain controlled, to ``max_strain``."""

    mode: Literal["tension", "compression"] = Field("tension", description="load direction")
    max_strain: float = Field(
        1.0e-3, gt=0, lt=0.5, description="largest axial strain magnitude (-)"
    )
    steps: int = Field(200, ge=1, le=100000, description="strain increments")
    band_width: float | None = Field(
        None,
        gt=0,
        description="with mazars.fracture_energy: width (m) of the crack band element tested",
    )


class ContinuumBendingLoadingConfig(Section):
    """Three-point bending: control, stop criteria.

    ``control = "crack_opening"`` prescribes the opening of the mid-span column at the
    bottom face (follows a snap-back of the deflection); ``"displacement"`` prescribes
    the plate displacement (the names of the lattice study's ``[loading] control``).
    The test stops at ``max_displacement`` (m, mid-span deflection), when the force
    falls below ``stop_force_fraction`` of the peak, or after ``max_steps`` (reported
    as the stop reasons ``max_displacement``, ``force_fraction`` and ``max_events``).
    """

    control: Literal["crack_opening", "displacement"] = Field(
        "crack_opening", description="what the loading prescribes"
    )
    max_displacement: float = Field(1.0e-3, gt=0, description="largest mid-span deflection (m)")
    stop_force_fraction: float = Field(
        0.1, ge=0, lt=1, description="post-peak force / peak force at which to stop (-)"
    )
    max_steps: int = Field(400, ge=1, le=100000, description="largest number of steps")
    step_fraction: float = Field(
        0.25, gt=0, le=1, description="first step / control value at first damage (-)"
    )
    max_step_factor: float = Field(
        4.0, gt=0, description="largest step / control value at first damage (-)"
    )
    force_resolution: float = Field(
        0.05, gt=0, le=1, description="largest force change per step / peak force (-)"
    )
