"""One loading stage of a damage problem: residual and stiffness for trial displacements.

A :class:`StageProblem` holds what stays fixed while the load changes: the
discretisation, the law and its regularisation, the boundary conditions (a
:class:`DofMap` over a base displacement), the elements present (a notch cut removes
some), and two loads that vary linearly with a load factor ``lambda`` in [0, 1] (an
isotropic eigenstrain field at the quadrature points and nodal forces). A force ``F``
of unknown magnitude along ``load_pattern`` (a loading plate) is the extra unknown of
an indirect control.

Creep (the effective modulus method, docs/continuum.md): during a stage with a creep
coefficient ``phi`` the law sees the elastic strain
``eps_e = (eps - eps_sh - eps_cr) / (1 + phi)``, so that the stress is
``(1 - D) C eps_e`` (the modulus ``E / (1 + phi)`` on the whole strain) and the damage
is driven by the elastic strain; ``eps_cr`` is a fixed (e, q, 3) strain, the creep
strain ``phi eps_e`` left by an earlier stage.

:meth:`StageProblem.evaluate` is pure: it returns the residual
``S^T (f_int - f_ext) - F p``, the stiffness asked for and the trial state of the law;
the state passed in is the last converged one and is not changed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from beamparticle.continuum.fem import Discretisation, DofMap
from beamparticle.continuum.mazars import (
    MaterialState,
    MaterialUpdate,
    MazarsLaw,
    update_material,
)
from beamparticle.continuum.regularisation import LocalSoftening, Regularisation

__all__ = ["StageProblem", "Evaluation", "ISOTROPIC"]

#: Voigt form of an isotropic in-plane strain of unit size (no shear).
ISOTROPIC = np.array([1.0, 1.0, 0.0])


@dataclass(frozen=True, eq=False)
class Evaluation:
    """The state of a stage at trial unknowns.

    ``residual`` (n,) in N; ``update`` the law's trial response; ``mechanical_strain``
    (e, q, 3); ``force_scale`` (N) a size of the internal forces for convergence tests.
    ``matrix`` is the reduced stiffness (CSC) or None, assembled by ``assemble`` when it
    is first asked for: a trial of a line search that is rejected never assembles one.
    """

    residual: np.ndarray
    update: MaterialUpdate
    mechanical_strain: np.ndarray
    force_scale: float
    assemble: Callable[[], object] | None = field(default=None, repr=False)

    @cached_property
    def matrix(self):
        """The reduced stiffness (CSC) at the trial, or None if it was not asked for."""
        return None if self.assemble is None else self.assemble()


@dataclass(frozen=True, eq=False)
class StageProblem:
    """A loading stage; see the module docstring.

    Parameters
    ----------
    discretisation : Discretisation
        The finite elements.
    law : MazarsLaw
        Mazars' parameters.
    dofmap : DofMap
        Reduced unknowns -> full displacement increments.
    base_displacement : numpy.ndarray
        (n_dofs,) displacement at the start of the stage (m).
    active : numpy.ndarray
        (n_elements,) elements present.
    regularisation : Regularisation
        Sets ``B_t`` at damage onset.
    eigenstrain_start, eigenstrain_end : numpy.ndarray or float
        (e, q) isotropic eigenstrain at ``lambda = 0`` and ``1``.
    force_start, force_end : numpy.ndarray or float
        (n_dofs,) nodal forces (N) at ``lambda = 0`` and ``1``.
    load_pattern : numpy.ndarray, optional
        (n,) reduced direction of the unknown force ``F``, or None.
    max_damage : float
        Upper bound of the damage (a residual stiffness keeps the matrix regular).
    creep_coefficient : float
        ``phi >= 0`` of the stage: the law sees the strain divided by ``1 + phi``.
    creep_strain : numpy.ndarray or float
        (e, q, 3) Voigt strain that carries no stress (the creep of an earlier stage).
    """

    discretisation: Discretisation
    law: MazarsLaw
    dofmap: DofMap
    base_displacement: np.ndarray
    active: np.ndarray
    regularisation: Regularisation = LocalSoftening()
    eigenstrain_start: np.ndarray | float = 0.0
    eigenstrain_end: np.ndarray | float = 0.0
    force_start: np.ndarray | float = 0.0
    force_end: np.ndarray | float = 0.0
    load_pattern: np.ndarray | None = None
    max_damage: float = 0.999999
    creep_coefficient: float = 0.0
    creep_strain: np.ndarray | float = 0.0

    @property
    def size(self) -> int:
        return self.dofmap.size

    def displacement(self, unknowns: np.ndarray) -> np.ndarray:
        """Return the full displacement (m) of the reduced `unknowns`."""
        return self.base_displacement + self.dofmap.expand(unknowns)

    def eigenstrain(self, factor: float) -> np.ndarray:
        """Return the eigenstrain (e, q) at the load factor."""
        start, end = self.eigenstrain_start, self.eigenstrain_end
        shape = self.discretisation.weights.shape
        return np.broadcast_to(start + factor * (np.asarray(end) - start), shape)

    def external_force(self, factor: float) -> np.ndarray:
        """Return the full nodal forces (N) at the load factor."""
        start, end = self.force_start, self.force_end
        return np.broadcast_to(
            start + factor * (np.asarray(end) - start), (self.discretisation.n_dofs,)
        )

    def mechanical_strain(self, unknowns: np.ndarray, factor: float) -> np.ndarray:
        """Return the strain (e, q, 3) the law sees: elastic, without eigen- and creep strains."""
        strain = self.discretisation.strain(self.displacement(unknowns))
        strain = strain - self.eigenstrain(factor)[..., None] * ISOTROPIC
        if np.ndim(self.creep_strain):
            strain = strain - self.creep_strain
        if self.creep_coefficient:
            strain = strain / (1.0 + self.creep_coefficient)
        return strain

    def evaluate(
        self,
        unknowns: np.ndarray,
        state: MaterialState,
        *,
        factor: float = 1.0,
        force: float = 0.0,
        matrix: str | None = "tangent",
    ) -> Evaluation:
        """Return the residual (and the ``"tangent"`` or ``"secant"`` matrix) at a trial.

        The matrix is assembled when the evaluation's ``matrix`` is first read.

        `state` is the last converged history; elements outside ``active`` keep it.
        """
        if matrix not in ("tangent", "secant", None):
            raise ValueError(f"matrix must be 'tangent', 'secant' or None, got {matrix!r}")
        discretisation = self.discretisation
        strain = self.mechanical_strain(unknowns, factor)
        trial_state = self.regularisation.assign(state, strain, self.law)
        update = update_material(
            strain,
            trial_state,
            self.law,
            max_damage=self.max_damage,
            tangent=matrix == "tangent",
        )
        if not self.active.all():
            update = _frozen_outside(update, state, self.active)
        element_forces = discretisation.element_forces(update.stress, self.active)
        residual, scale = self._residual(element_forces, factor, force)
        assemble = None
        if matrix == "tangent":

            def assemble():
                return self._assemble(update.tangent)

        elif matrix == "secant":
            secant_state = update.state

            def assemble():
                return self.elastic_matrix(secant_state)

        return Evaluation(
            residual=residual,
            update=update,
            mechanical_strain=strain,
            force_scale=scale,
            assemble=assemble,
        )

    def evaluate_with_damage(
        self, unknowns: np.ndarray, damage: np.ndarray, *, factor: float = 1.0, force=0.0
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Return the residual, stresses, mechanical strains and force scale for a fixed `damage`.

        The stresses ``(1 - D) C eps_m`` are linear in the unknowns (used by the
        IMPL-EX integration, where the damage is extrapolated from the last steps).
        """
        discretisation = self.discretisation
        strain = self.mechanical_strain(unknowns, factor)
        stress = (1.0 - damage)[..., None] * np.einsum("...j,ij->...i", strain, self.law.stiffness)
        element_forces = discretisation.element_forces(stress, self.active)
        residual, scale = self._residual(element_forces, factor, force)
        return residual, stress, strain, scale

    def _residual(self, element_forces: np.ndarray, factor: float, force) -> tuple:
        """Reduced residual of the element forces and its force scale (N)."""
        discretisation = self.discretisation
        internal = np.bincount(
            discretisation.element_dofs.ravel(),
            element_forces.ravel(),
            minlength=discretisation.n_dofs,
        )
        residual = self.dofmap.reduce(internal - self.external_force(factor))
        if self.load_pattern is not None:
            residual = residual - force * self.load_pattern
        return residual, float(np.sqrt(np.sum(element_forces**2)))

    def _assemble(self, material_matrix: np.ndarray):
        if self.creep_coefficient:
            # d sigma / d eps: the law's matrix on the strain divided by 1 + phi.
            material_matrix = material_matrix / (1.0 + self.creep_coefficient)
        matrices = self.discretisation.element_matrices(material_matrix, self.active)
        return self.dofmap.assemble(self.discretisation, matrices)

    def elastic_matrix(self, state: MaterialState):
        """Return the secant stiffness of `state` (CSC), without evaluating the law."""
        return self._assemble((1.0 - state.damage)[..., None, None] * self.law.stiffness)


def _frozen_outside(update: MaterialUpdate, state: MaterialState, active) -> MaterialUpdate:
    """Return `update` with the history of inactive elements kept at `state`."""
    keep = ~active[:, None]
    frozen = MaterialState(
        kappa=np.where(keep, state.kappa, update.state.kappa),
        damage=np.where(keep, state.damage, update.state.damage),
        band_scale=np.where(keep, state.band_scale, update.state.band_scale),
        # checked point by point against kappa when used: stale where frozen, so redone
        history_damage=update.state.history_damage,
    )
    return MaterialUpdate(
        stress=update.stress,
        state=frozen,
        equivalent_strain=update.equivalent_strain,
        loading=update.loading & ~keep,
        tangent_of=None if update.tangent_of is None else lambda: update.tangent,
    )
