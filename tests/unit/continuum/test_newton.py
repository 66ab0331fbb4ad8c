"""Newton steps with line search under load-factor and linear controls, on small bars."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from beamparticle.continuum.equilibrium import (
    ContinuumSolverOptions,
    ContinuumStatistics,
    EnergyReleaseControl,
    LinearControl,
    LoadFactorControl,
    NoConvergence,
    initial_equilibrium,
)
from beamparticle.continuum.mazars import MaterialState
from beamparticle.continuum.newton import _line_search, solve_step
from beamparticle.continuum.problem import StageProblem
from tests.continuum_helpers import LAW, bar, pulled_bar


def test_elastic_step_converges_in_one_iteration():
    stage, start, end, pattern = pulled_bar()
    control = LinearControl(pattern, "end displacement")
    stats = ContinuumStatistics()
    result = solve_step(stage, start, 5e-6, control, stats=stats)
    assert result.iterations == 1 and stats.factorisations == 1
    # force = E A strain
    area = 0.02 * 0.05
    assert result.force == pytest.approx(34e9 * area * 5e-6 / 0.1, rel=1e-10)
    assert result.unknowns[end] == pytest.approx(5e-6)


def test_softening_bar_follows_the_closed_form_force():
    stage, current, _, pattern = pulled_bar(n=1, max_damage=1.0)
    control = LinearControl(pattern)
    for target in np.linspace(2e-6, 5e-5, 25):
        current = solve_step(stage, current, target, control)
    strain = 5e-5 / 0.1
    expected = 34e9 * strain * np.exp(-1e4 * (strain - 1e-4)) * 0.02 * 0.05
    assert current.force == pytest.approx(expected, rel=1e-6)


def test_load_factor_and_force_controls_agree_for_a_linear_problem():
    discretisation, dofmap, end, pattern = bar()
    active = np.ones(discretisation.n_elements, dtype=bool)
    full_pattern = np.zeros(discretisation.n_dofs)
    right = np.flatnonzero(discretisation.mesh.p[0] > 0.1 - 1e-12)
    full_pattern[2 * right] = 1.0 / right.size * 100.0  # 100 N in total
    forced = StageProblem(
        discretisation,
        LAW,
        dofmap,
        np.zeros(discretisation.n_dofs),
        active,
        force_end=full_pattern,
    )
    state = MaterialState.virgin(discretisation.weights.shape, LAW)
    by_factor = solve_step(forced, initial_equilibrium(forced, state), 1.0, LoadFactorControl())
    displaced = StageProblem(
        discretisation, LAW, dofmap, np.zeros(discretisation.n_dofs), active, load_pattern=pattern
    )
    by_displacement = solve_step(
        displaced,
        initial_equilibrium(displaced, state),
        by_factor.unknowns[end],
        LinearControl(pattern),
    )
    assert by_displacement.force == pytest.approx(100.0, rel=1e-9)


def test_impossible_step_raises():
    stage, start, _, pattern = pulled_bar(n=1)
    with pytest.raises(NoConvergence):
        solve_step(
            stage,
            start,
            1e-2,
            LinearControl(pattern),
            options=ContinuumSolverOptions(max_iterations=2),
        )


def test_a_stalled_step_is_accepted_within_the_stalled_tolerance_and_counted():
    # a tolerance below round-off cannot be met: the iterations stall at round-off
    stage, start, _, pattern = pulled_bar(n=1, max_damage=1.0)
    control = LinearControl(pattern)
    current = start
    for target in np.linspace(2e-6, 2e-5, 10):  # into the softening branch
        current = solve_step(stage, current, target, control)
    stats = ContinuumStatistics()
    stalled = ContinuumSolverOptions(tolerance=1e-30, stalled_tolerance=1e-6)
    accepted = solve_step(stage, current, 2.2e-5, control, options=stalled, stats=stats)
    assert stats.stalled_steps == 1
    assert accepted.iterations >= stalled.stall_iterations
    converged = solve_step(stage, current, 2.2e-5, control)
    assert accepted.force == pytest.approx(converged.force, rel=1e-12)
    never = ContinuumSolverOptions(tolerance=1e-30, stalled_tolerance=None)
    with pytest.raises(NoConvergence):
        solve_step(stage, current, 2.2e-5, control, options=never)


def test_released_energy_is_the_energy_dissipated_by_a_softening_bar():
    stage, current, _, pattern = pulled_bar(n=1, max_damage=1.0)
    control = LinearControl(pattern)
    work = 0.0
    for target in np.linspace(2e-6, 4e-5, 20):
        following = solve_step(stage, current, target, control)
        work += 0.5 * (current.force + following.force) * (target - control.value(current))
        current = following
    dissipated = work - 0.5 * current.force * control.value(current)
    assert dissipated > 0
    assert current.released_energy == pytest.approx(dissipated, rel=1e-9)


def test_energy_release_control_follows_the_closed_form_softening():
    stage, current, end, pattern = pulled_bar(n=1, max_damage=1.0)
    for target in np.linspace(2e-6, 2e-5, 10):
        current = solve_step(stage, current, target, LinearControl(pattern))
    control = EnergyReleaseControl(pattern)
    for _ in range(10):
        current = solve_step(stage, current, control.value(current) + 2e-4, control)
    strain = current.unknowns[end] / 0.1
    expected = 34e9 * strain * np.exp(-1e4 * (strain - 1e-4)) * 0.02 * 0.05
    assert strain > 2e-4  # well into the softening branch
    assert current.force == pytest.approx(expected, rel=1e-6)


def test_the_line_search_assembles_only_the_accepted_trial(monkeypatch):
    """A rejected trial (here the full step, twice too long) computes no matrix."""
    stage, start, _, pattern = pulled_bar(n=2)
    force = 100.0  # N, elastic
    first = stage.evaluate(start.unknowns, start.state, force=force)
    newton = -spla.spsolve(first.matrix.tocsc(), first.residual)
    assembled = []
    assemble = StageProblem._assemble
    monkeypatch.setattr(
        StageProblem, "_assemble", lambda self, m: assembled.append(1) or assemble(self, m)
    )
    stats = ContinuumStatistics()
    norm0 = float(np.linalg.norm(first.residual))
    best, eta = _line_search(
        stage, start.state, start.unknowns, force, 2.0 * newton, 0.0, 1.0, norm0,
        "tangent", True, stats,
    )  # fmt: skip
    assert stats.line_search_evaluations == 1 and eta == pytest.approx(0.5)
    assert assembled == []
    fresh = stage.evaluate(start.unknowns + eta * 2.0 * newton, start.state, force=force)
    assert abs(best.matrix - fresh.matrix).max() == 0.0 and len(assembled) == 2
    np.testing.assert_array_equal(best.residual, fresh.residual)


def test_the_matrix_of_an_evaluation_is_the_tangent_assembled_when_read():
    stage, start, _, pattern = pulled_bar(n=2)
    unknowns = 3e-5 * pattern  # past the threshold: a damaging, non-symmetric tangent
    evaluation = stage.evaluate(unknowns, start.state, force=0.0, matrix="tangent")
    assert "tangent" not in evaluation.update.__dict__  # not computed yet
    eager = stage._assemble(evaluation.update.tangent)
    assert evaluation.update.loading.any()
    assert abs(evaluation.matrix - eager).max() == 0.0
    assert stage.evaluate(unknowns, start.state, matrix=None).matrix is None
