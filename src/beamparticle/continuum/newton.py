"""One equilibrium step of a damage stage by Newton iterations with a line search.

Each iteration solves with the tangent (:class:`~.equilibrium.TangentStiffness`:
non-symmetric, SuperLU with a fill-reducing order computed once per stage) or the
secant ``(1 - D) C`` (:class:`~.equilibrium.SecantStiffness`); the linear solver is a
strategy too (:mod:`.linear`). Under an indirect control (:class:`~.equilibrium.LinearControl`,
:class:`~.equilibrium.EnergyReleaseControl`) the force ``F`` on the loading plate is
the extra unknown of the bordered system
``[K -p; c^T c_F] [dq; dF] = -[r; a + c.q + c_F F - target]``, solved with two solves
of ``K``. A
backtracking line search on the residual norm damps iterations that do not reduce it
(Armijo with quadratic interpolation).
"""

from __future__ import annotations

import logging

import numpy as np

from beamparticle.continuum.equilibrium import (
    ContinuumSolverOptions,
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
from beamparticle.continuum.fem import DofMap
from beamparticle.continuum.linear import fill_reducing_order
from beamparticle.continuum.problem import StageProblem

__all__ = ["fill_reducing", "solve_step"]

logger = logging.getLogger(__name__)


def fill_reducing(dofmap: DofMap, stage_matrix) -> DofMap:
    """Return `dofmap` renumbered in a fill-reducing order of the matrix (CSC).

    CHOLMOD's ordering (AMD or nested dissection) when scikit-sparse is installed,
    else SuperLU's minimum degree on ``A^T + A``. The order depends only on the
    sparsity pattern, which stays the same for the whole stage.
    """
    return dofmap.renumbered(fill_reducing_order(stage_matrix))


def _factorise(stage, evaluation, unknowns, state, factor, force, options, stats):
    """Factorise the iteration matrix; fall back to the secant if the tangent is singular."""
    solver = options.linear_solver
    matrix = evaluation.matrix  # assembled now, outside the factorisation's time
    with stats.factorising():
        try:
            return solver.factorise(matrix, stage, evaluation)
        except RuntimeError:
            stats.secant_fallbacks += 1
            secant = stage.evaluate(unknowns, state, factor=factor, force=force, matrix="secant")
            return solver.factorise(secant.matrix, stage, secant)


def solve_step(
    stage: StageProblem,
    start: Equilibrium,
    target: float,
    control: LoadFactorControl | LinearControl | EnergyReleaseControl,
    *,
    options: ContinuumSolverOptions | None = None,
    stats: ContinuumStatistics | None = None,
) -> Equilibrium:
    """Return the equilibrium of `stage` where `control` reaches `target`.

    Starts from the converged `start` (its history is the one damage grows from).
    Raises :class:`~.equilibrium.NoConvergence` if the iterations fail.
    """
    options = options or ContinuumSolverOptions()
    stats = stats if stats is not None else ContinuumStatistics()
    state = start.state
    matrix_kind = options.stiffness.name
    unknowns = start.unknowns.copy()
    force = start.force
    indirect = not isinstance(control, LoadFactorControl)
    factor = start.factor if indirect else target
    if indirect and stage.load_pattern is None:
        raise ValueError(f"a {type(control).__name__} needs a stage with a load_pattern")
    constraint = control.constraint(start) if indirect else None
    # The first iteration reuses the factorisation of the last step (a tangent near the
    # start, with the points that were damaging still damaging): no new matrix.
    factorisation = start.factorisation
    evaluation = stage.evaluate(
        unknowns, state, factor=factor, force=force, matrix=None if factorisation else matrix_kind
    )
    history = []
    for iteration in range(1, options.max_iterations + 1):
        residual = evaluation.residual
        residual_norm = norm(residual)
        if not np.isfinite(residual_norm):
            raise NoConvergence("the residual is not finite")
        history.append(residual_norm)
        scale = evaluation.force_scale
        if indirect:
            scale = max(scale, abs(force) * norm(stage.load_pattern))
        gap = constraint_value(constraint, unknowns, force) - target if indirect else 0.0
        gap_ok = abs(gap) <= 1e-10 * max(abs(target), 1e-300)
        converged = residual_norm <= options.tolerance * scale
        if (gap_ok or not indirect) and not converged and _stalled(history, scale, options):
            stats.stalled_steps += 1
            logger.debug(
                "step accepted stalled at residual %.3g N (scale %.3g N)", residual_norm, scale
            )
            converged = True
        if converged and (gap_ok or not indirect) and iteration > 1:
            return Equilibrium(
                unknowns,
                factor,
                force,
                evaluation.update.state,
                evaluation,
                iteration - 1,
                factorisation,
                released_energy(stage, start, unknowns, force),
            )
        stats.iterations += 1
        if factorisation is None or iteration > 1:
            factorisation = _factorise(
                stage, evaluation, unknowns, state, factor, force, options, stats
            )
        if indirect:
            solved = factorisation.solve(np.column_stack([residual, stage.load_pattern]))
            along_r, along_p = solved[:, 0], solved[:, 1]
            force_step = bordered_force_step(constraint, along_r, along_p, gap)
            step = -along_r + force_step * along_p
        else:
            force_step = 0.0
            step = -factorisation.solve(residual)
        if not np.all(np.isfinite(step)):
            raise NoConvergence("the linear solve gave non-finite values")
        # The first step of an indirect control must land on the constraint: no damping.
        damp = options.line_search and not (indirect and not gap_ok)
        evaluation, eta = _line_search(
            stage,
            state,
            unknowns,
            force,
            step,
            force_step,
            factor,
            residual_norm,
            matrix_kind,
            damp,
            stats,
        )
        unknowns = unknowns + eta * step
        force = force + eta * force_step
        logger.debug(
            "iteration %d: residual %.3g N (scale %.3g N), step %.3g, eta %.2f, loading %d",
            iteration,
            residual_norm,
            scale,
            norm(step),
            eta,
            int(evaluation.update.loading.sum()),
        )
    raise NoConvergence(
        f"no convergence in {options.max_iterations} iterations "
        f"(residual {residual_norm:.3g} N against {options.tolerance * scale:.3g} N)"
    )


def _stalled(history: list, scale: float, options: ContinuumSolverOptions) -> bool:
    """Return whether iterations with residual norms `history` have stalled acceptably.

    Stalled: at least ``options.stall_iterations`` iterations, the residual within
    ``options.stalled_tolerance`` of `scale` and not halved over the last three.
    """
    if options.stalled_tolerance is None or len(history) <= options.stall_iterations:
        return False
    return history[-1] <= options.stalled_tolerance * scale and history[-1] > 0.5 * history[-4]


def _line_search(
    stage, state, unknowns, force, step, force_step, factor, norm0, matrix_kind, damp, stats
):
    """Return the evaluation at the accepted ``eta`` (with its matrix) and ``eta``.

    Only the accepted trial computes the law's tangent and assembles its matrix (when
    the iteration factorises it).
    """

    def trial(eta, matrix):
        return stage.evaluate(
            unknowns + eta * step,
            state,
            factor=factor,
            force=force + eta * force_step,
            matrix=matrix,
        )

    full = trial(1.0, matrix_kind)
    if not damp:
        return full, 1.0
    merit0 = norm0**2
    merit = norm(full.residual) ** 2
    eta = 1.0
    best, best_eta, best_merit = full, 1.0, merit
    for _ in range(6):
        if np.isfinite(merit) and merit <= (1.0 - 1e-4 * eta) * merit0:
            break
        # Minimiser of the parabola through merit(0), slope -2 merit(0) and merit(eta).
        denominator = merit - merit0 + 2.0 * eta * merit0
        guess = eta**2 * merit0 / denominator if np.isfinite(merit) and denominator > 0 else 0.0
        eta = float(np.clip(guess, 0.1 * eta, 0.5 * eta))
        stats.line_search_evaluations += 1
        evaluation = trial(eta, matrix_kind)
        merit = norm(evaluation.residual) ** 2
        if merit < best_merit:
            best, best_eta, best_merit = evaluation, eta, merit
    return best, best_eta
