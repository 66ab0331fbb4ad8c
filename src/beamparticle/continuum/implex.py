"""IMPL-EX steps: the iteration-free integration of a damage stage.

IMPL-EX (Oliver, Huespe and Cante 2008, *An implicit/explicit integration scheme to
increase computability of non-linear material and contact/friction problems*, Comput.
Methods Appl. Mech. Engrg. 197): the damage is extrapolated from the last two steps,
so that the stresses are linear in the displacements and equilibrium is one solve;
the law is then updated implicitly at the new strains. There are no iterations, so no
convergence to lose where the damaged state stops being unique or stable (a layer
softening uniformly along a drying face); the price is a first-order error in the
increment, which the verification tests measure against Newton.
"""

from __future__ import annotations

import numpy as np

from beamparticle.continuum.equilibrium import (
    ContinuumStatistics,
    EnergyReleaseControl,
    Equilibrium,
    LinearControl,
    LoadFactorControl,
    NoConvergence,
    bordered_force_step,
    constraint_value,
    norm,
    released_energy,
)
from beamparticle.continuum.linear import lu_factor
from beamparticle.continuum.mazars import MaterialState, MaterialUpdate
from beamparticle.continuum.problem import Evaluation, StageProblem

__all__ = ["implex_step", "equilibrium_with_frozen_damage"]


def _factorised_secant(stage: StageProblem, state: MaterialState, stats: ContinuumStatistics):
    """Return the LU factors of the secant matrix of `state`, counted in `stats`."""
    with stats.factorising():
        return lu_factor(stage.elastic_matrix(state))


def implex_step(
    stage: StageProblem,
    start: Equilibrium,
    target: float,
    control: LoadFactorControl | LinearControl | EnergyReleaseControl,
    previous_damage: np.ndarray,
    ratio: float,
    *,
    stats: ContinuumStatistics | None = None,
) -> Equilibrium:
    """Return the state where `control` reaches `target` by one IMPL-EX step.

    The damage is extrapolated, ``D~ = D_n + ratio (D_n - D_n-1)`` (``ratio`` = this
    increment / the last one), kept between ``D_n`` and the damage bound; equilibrium
    with it is one solve of the secant matrix (with the bordered system of a
    :class:`~.equilibrium.LinearControl`). The law is then updated implicitly at the
    new strains, which gives the history extrapolated at the next step.

    Parameters
    ----------
    stage : StageProblem
        The loading stage.
    start : Equilibrium
        The last converged state (``D_n``).
    target : float
        Value of the control to reach.
    control : LoadFactorControl or LinearControl
        What the step prescribes.
    previous_damage : numpy.ndarray
        (e, q) damage of the step before `start` (``D_n-1``).
    ratio : float
        This increment of the control / the last one (-).
    stats : ContinuumStatistics, optional
        Counts to add to.
    """
    stats = stats if stats is not None else ContinuumStatistics()
    indirect = not isinstance(control, LoadFactorControl)
    factor = start.factor if indirect else target
    damage = start.state.damage
    extrapolated = np.clip(damage + ratio * (damage - previous_damage), damage, stage.max_damage)
    residual, _, _, load_scale = stage.evaluate_with_damage(
        start.unknowns, extrapolated, factor=factor, force=start.force
    )
    load_scale = max(load_scale, norm(residual))
    frozen = MaterialState(start.state.kappa, extrapolated, start.state.band_scale)
    factorisation = _factorised_secant(stage, frozen, stats)
    stats.iterations += 1
    force = start.force
    if indirect:
        solved = factorisation.solve(np.column_stack([residual, stage.load_pattern]))
        along_r, along_p = solved[:, 0], solved[:, 1]
        constraint = control.constraint(start)
        gap = constraint_value(constraint, start.unknowns, start.force) - target
        force_step = bordered_force_step(constraint, along_r, along_p, gap)
        unknowns = start.unknowns - along_r + force_step * along_p
        force = force + force_step
    else:
        unknowns = start.unknowns - factorisation.solve(residual)
    residual, stress, strain, scale = stage.evaluate_with_damage(
        unknowns, extrapolated, factor=factor, force=force
    )
    if not np.all(np.isfinite(unknowns)) or norm(residual) > 1e-6 * max(scale, load_scale):
        raise NoConvergence("the IMPL-EX solve did not reach equilibrium")
    implicit = stage.evaluate(unknowns, start.state, factor=factor, force=force, matrix=None)
    update = MaterialUpdate(
        stress=stress,
        state=implicit.update.state,
        equivalent_strain=implicit.update.equivalent_strain,
        loading=implicit.update.loading,
    )
    evaluation = Evaluation(residual, update, strain, scale)
    stats.implex_steps += 1
    return Equilibrium(
        unknowns,
        factor,
        force,
        implicit.update.state,
        evaluation,
        1,
        released_energy=released_energy(stage, start, unknowns, force),
    )


def equilibrium_with_frozen_damage(
    stage: StageProblem, current: Equilibrium, stats: ContinuumStatistics
) -> Equilibrium:
    """Return the state balanced with the damage of `current`'s history (one solve).

    An IMPL-EX step is in equilibrium with the extrapolated damage; a load-factor path
    ends with this solve so that the next stage starts from a balanced state.
    """
    state = current.state
    residual, _, _, _ = stage.evaluate_with_damage(
        current.unknowns, state.damage, factor=current.factor, force=current.force
    )
    factorisation = _factorised_secant(stage, state, stats)
    unknowns = current.unknowns - factorisation.solve(residual)
    residual, stress, strain, scale = stage.evaluate_with_damage(
        unknowns, state.damage, factor=current.factor, force=current.force
    )
    update = MaterialUpdate(
        stress=stress,
        state=state,
        equivalent_strain=current.evaluation.update.equivalent_strain,
        loading=np.zeros_like(state.damage, dtype=bool),
    )
    evaluation = Evaluation(residual, update, strain, scale)
    return Equilibrium(
        unknowns,
        current.factor,
        current.force,
        state,
        evaluation,
        1,
        released_energy=released_energy(stage, current, unknowns, current.force),
    )
