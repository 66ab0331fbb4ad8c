"""Three-point bending of a (notched, possibly shrunk) beam with Mazars damage: the run.

Stages of :func:`run_continuum_bending` on a :class:`~.bending_setup.ContinuumBendingSetup`,
in the order of the lattice test (:mod:`beamparticle.lattice.bending`):

1. shrinkage (if a field is given): the eigenstrain is ramped up while the beam rests
   on two point supports at the support centres (statically determinate: no
   reaction, so the supports do not restrain the shrinkage); with a creep coefficient
   ``phi`` the law sees the strain divided by ``1 + phi`` (effective modulus), and the
   creep strain ``phi eps_e`` it leaves is kept in the later stages, which run at the
   instantaneous modulus;
2. notch cut (if the notch is cut after drying and the beam has one): the forces of
   the notch elements are released gradually, with the damage kept;
3. resting (if the beam has a weight, ``density > 0``): the support plates are placed
   on the beam at zero force and its weight, ``rho g`` over the elements present,
   grows from 0 to its full value; the supports then carry it;
4. bending: the loading plate is placed at zero force, the deflection or the crack
   opening is increased, the plate force ``F`` is the unknown that goes with it; the
   weight stays.

Force, deflection and opening are measured from the start of stage 4: the test starts
at zero force, and the support reactions balance ``F`` plus the weight. The test ends
with a :class:`~beamparticle.stopping.StopReason` and a sentence saying what happened.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from functools import partial
from typing import Literal

import numpy as np

from beamparticle.continuum.bending_setup import (
    ContinuumBendingSetup,
    bending_stage,
    first_damage_force,
    ordered_stage,
    resting_dofmap,
    support_reactions,
    supports_dofmap,
    weakened_centre,
)
from beamparticle.continuum.equilibrium import (
    ContinuumSolverOptions,
    ContinuumStatistics,
    EnergyReleaseControl,
    Equilibrium,
    LoadFactorControl,
    dot,
    initial_equilibrium,
)
from beamparticle.continuum.linear import lu_factor
from beamparticle.continuum.mazars import MaterialState, MazarsLaw
from beamparticle.continuum.path import Stepping, follow_path
from beamparticle.continuum.problem import StageProblem
from beamparticle.continuum.regularisation import LocalSoftening, Regularisation
from beamparticle.continuum.result import BendingResult, EnergyLedger, StageRecord
from beamparticle.coupling.shrinkage import ShrinkageField
from beamparticle.progress import NullProgress
from beamparticle.stopping import StopReason

__all__ = [
    "ContinuumBendingLoading",
    "run_shrinkage",
    "run_continuum_bending",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class ContinuumBendingLoading:
    """Options of the bending stage (see :class:`~.config.ContinuumBendingLoadingConfig`).

    ``control`` is what the steps prescribe: ``"crack_opening"``, the opening of the
    gauge at the bottom face (follows a snap-back of the deflection), or
    ``"displacement"``, the mid-span deflection. The test stops when the deflection
    reaches ``max_displacement`` (m), when past the peak the force falls to
    ``stop_force_fraction`` of it, or after ``max_steps`` steps. The shrinkage is
    ramped up in ``shrinkage_increments`` steps, the notch released and the weight laid
    on the supports in ``stage_increments`` steps each.
    """

    control: Literal["crack_opening", "displacement"] = "crack_opening"
    max_displacement: float = 1.0e-3
    stop_force_fraction: float = 0.1
    max_steps: int = 400
    step_fraction: float = 0.25
    max_step_factor: float = 4.0
    force_resolution: float = 0.05
    shrinkage_increments: int = 20
    notch_after_shrinkage: bool = True
    stage_increments: int = 4


def _load_factor_stepping(increments: int) -> Stepping:
    step = 1.0 / increments
    return Stepping(initial=step, maximum=step, minimum=step / 1024)


def run_shrinkage(
    setup: ContinuumBendingSetup,
    law: MazarsLaw,
    shrinkage: ShrinkageField,
    *,
    regularisation: Regularisation | None = None,
    active: np.ndarray | None = None,
    increments: int = 20,
    max_damage: float = 0.999999,
    creep_coefficient: float = 0.0,
    options: ContinuumSolverOptions | None = None,
    stats: ContinuumStatistics | None = None,
    state: MaterialState | None = None,
    task=None,
) -> tuple[Equilibrium, StageProblem, StageRecord]:
    """Ramp the shrinkage eigenstrain up on the beam at rest; return the end state.

    Returns the final equilibrium, its stage (for the full displacement) and a record
    of the stage (load factors, energies). With `creep_coefficient` ``phi > 0`` the
    stage runs at the effective modulus ``E / (1 + phi)``: the law sees the strain
    divided by ``1 + phi`` (:class:`~.problem.StageProblem`), so the stresses and the
    damage are those of the eigenstrain divided by ``1 + phi`` while the displacements
    keep the free shrinkage whole; the stage's record counts the elastic part of the
    work (the creep's is not stored). `state` is the history the stage starts from
    (default: undamaged).
    """
    regularisation = regularisation or LocalSoftening()
    options = options or ContinuumSolverOptions()
    discretisation = setup.discretisation
    active = np.ones(discretisation.n_elements, dtype=bool) if active is None else active
    points = discretisation.quadrature_points
    eigenstrain = shrinkage(points.reshape(-1, 2)).reshape(points.shape[:2])
    stage = ordered_stage(
        setup,
        law,
        resting_dofmap(setup, active),
        active,
        base_displacement=np.zeros(discretisation.n_dofs),
        regularisation=regularisation,
        eigenstrain_end=eigenstrain,
        max_damage=max_damage,
        creep_coefficient=creep_coefficient,
    )
    if state is None:
        state = MaterialState.virgin(discretisation.weights.shape, law)
    return _ramp("shrinkage", stage, state, increments, options=options, stats=stats, task=task)


def creep_strain_of(stage: StageProblem, equilibrium: Equilibrium):
    """Return the creep strain (e, q, 3) a stage leaves: ``phi eps_e`` (0.0 without creep).

    With it subtracted, the strain at the end of the stage gives the same elastic strain
    (and stresses) at the instantaneous modulus: ``eps - eps_sh - phi eps_e = eps_e``.
    """
    if not stage.creep_coefficient:
        return stage.creep_strain
    return stage.creep_strain + stage.creep_coefficient * equilibrium.evaluation.mechanical_strain


def _notch_cut_stage(setup, law, previous_stage, equilibrium, *, regularisation, max_damage):
    """Return the stage releasing the forces of the notch elements on the beam at rest."""
    discretisation = setup.discretisation
    active = ~setup.notch
    notch_forces = discretisation.internal_force(
        equilibrium.evaluation.update.stress, setup.notch.astype(float)
    )
    return ordered_stage(
        setup,
        law,
        resting_dofmap(setup, active),
        active,
        base_displacement=previous_stage.displacement(equilibrium.unknowns),
        regularisation=regularisation,
        eigenstrain_start=previous_stage.eigenstrain_end,
        eigenstrain_end=previous_stage.eigenstrain_end,
        force_start=-notch_forces,
        force_end=np.zeros(discretisation.n_dofs),
        max_damage=max_damage,
        creep_strain=creep_strain_of(previous_stage, equilibrium),
    )


def _resting_stage(setup, law, base, weight, *, eigenstrain, creep_strain, **options):
    """Return the stage laying the `weight` on the support plates, placed at zero force."""
    active = ~setup.notch
    return ordered_stage(
        setup,
        law,
        supports_dofmap(setup, active),
        active,
        base_displacement=base,
        eigenstrain_start=eigenstrain,
        eigenstrain_end=eigenstrain,
        force_end=weight,
        creep_strain=creep_strain,
        **options,
    )


def _ramp(name, stage, state, increments, *, options, stats, task):
    """Take `stage` from load factor 0 to 1 in `increments` steps from material `state`.

    Returns the last equilibrium, the stage and its record.
    """
    start = initial_equilibrium(stage, state)
    record = StageRecord(name, EnergyLedger.starting(stage, start))
    follow_path(
        stage,
        start,
        LoadFactorControl(),
        _load_factor_stepping(increments),
        end=1.0,
        on_step=record.observe,
        options=options,
        stats=stats,
        task=task,
    )
    return record.last, stage, record


def run_continuum_bending(
    setup: ContinuumBendingSetup,
    law: MazarsLaw,
    *,
    regularisation: Regularisation | None = None,
    shrinkage: ShrinkageField | None = None,
    loading: ContinuumBendingLoading | None = None,
    creep_coefficient: float = 0.0,
    density: float = 0.0,
    centre_damage: float = 0.0,
    max_damage: float = 0.999999,
    options: ContinuumSolverOptions | None = None,
    progress=None,
) -> BendingResult:
    """Return the force-deflection response of three-point bending with Mazars damage.

    The result's ``stop_reason`` is :attr:`~beamparticle.stopping.StopReason.MAX_DISPLACEMENT`,
    :attr:`~beamparticle.stopping.StopReason.FORCE_FRACTION`, or
    :attr:`~beamparticle.stopping.StopReason.MAX_EVENTS` when ``loading.max_steps``
    steps ran out (the continuum's events are its steps); ``stop_detail`` says at which
    force and deflection, and where Newton gave way to IMPL-EX steps if it did.

    Parameters
    ----------
    setup : ContinuumBendingSetup
        Mesh and node sets (:func:`~.bending_setup.continuum_bending_setup`).
    law : MazarsLaw
        Mazars' parameters.
    regularisation : Regularisation, optional
        The crack band, or none (local softening).
    shrinkage : ShrinkageField, optional
        Eigenstrain field applied before the load (None: no shrinkage).
    loading : ContinuumBendingLoading, optional
        Control and stop criteria.
    creep_coefficient : float
        ``phi >= 0``: the shrinkage stage runs at the effective modulus ``E / (1 + phi)``
        (0: no creep).
    density : float
        Density of the beam (kg/m^3) for its weight on the supports (0: weightless, no
        resting stage).
    centre_damage : float
        Initial damage of the centre column of an unnotched beam
        (:func:`~.bending_setup.weakened_centre`; 0: none).
    max_damage : float
        Upper bound of the damage.
    options : ContinuumSolverOptions, optional
        Newton and IMPL-EX options.
    progress : Progress, optional
        Progress reporter (``progress.start``); nothing is reported by default.
    """
    started = time.perf_counter()
    progress = progress or NullProgress()
    regularisation = regularisation or LocalSoftening()
    loading = loading or ContinuumBendingLoading()
    options = options or ContinuumSolverOptions()
    discretisation = setup.discretisation
    stats = ContinuumStatistics()
    n_elements = discretisation.n_elements
    all_elements = np.ones(n_elements, dtype=bool)
    cut_later = shrinkage is not None and loading.notch_after_shrinkage
    active = all_elements if cut_later else ~setup.notch
    records = []
    base = np.zeros(discretisation.n_dofs)
    state = weakened_centre(setup, law, centre_damage)
    eigenstrain = 0.0
    creep_strain = 0.0
    shrinkage_state = None
    law_options = dict(regularisation=regularisation, max_damage=max_damage)
    ramp_options = dict(options=options, stats=stats)
    if shrinkage is not None:
        task = progress.start("shrinkage", loading.shrinkage_increments)
        equilibrium, stage, record = run_shrinkage(
            setup,
            law,
            shrinkage,
            regularisation=regularisation,
            active=active,
            increments=loading.shrinkage_increments,
            max_damage=max_damage,
            creep_coefficient=creep_coefficient,
            options=options,
            stats=stats,
            state=state,
            task=task,
        )
        task.close()
        records.append(record)
        shrinkage_state = equilibrium.state
        if cut_later and setup.specimen.has_notch:
            task = progress.start("notch cut", loading.stage_increments)
            stage = _notch_cut_stage(setup, law, stage, equilibrium, **law_options)
            equilibrium, stage, record = _ramp(
                "notch cut",
                stage,
                equilibrium.state,
                loading.stage_increments,
                **ramp_options,
                task=task,
            )
            task.close()
            records.append(record)
        base = stage.displacement(equilibrium.unknowns)
        state = equilibrium.state
        eigenstrain = stage.eigenstrain_end
        creep_strain = creep_strain_of(stage, equilibrium)
    weight = None
    if density > 0:
        weight = discretisation.weight_force(density, ~setup.notch)
        task = progress.start("resting", loading.stage_increments)
        stage = _resting_stage(
            setup,
            law,
            base,
            weight,
            eigenstrain=eigenstrain,
            creep_strain=creep_strain,
            **law_options,
        )
        equilibrium, stage, record = _ramp(
            "resting", stage, state, loading.stage_increments, **ramp_options, task=task
        )
        task.close()
        records.append(record)
        base = stage.displacement(equilibrium.unknowns)
        state = equilibrium.state
    stage, deflection, opening = bending_stage(
        setup,
        law,
        base=base,
        state=state,
        eigenstrain=eigenstrain,
        creep_strain=creep_strain,
        weight=weight,
        regularisation=regularisation,
        max_damage=max_damage,
    )
    control = opening if loading.control == "crack_opening" else deflection
    start = initial_equilibrium(stage, state, factor=1.0)
    unit = lu_factor(stage.elastic_matrix(state)).solve(stage.load_pattern)
    onset_force = first_damage_force(stage, state, unit)
    onset = abs(dot(control.vector, unit)) * onset_force
    stepping = Stepping(
        initial=loading.step_fraction * onset,
        maximum=loading.max_step_factor * onset,
        minimum=1e-4 * loading.step_fraction * onset,
    )
    record = StageRecord("bending", EnergyLedger.starting(stage, start))
    curve = _BendingCurve(deflection, opening, loading, setup=setup, stage=stage)
    curve.observe(start)

    def on_step(equilibrium):
        record.observe(equilibrium)
        curve.observe(equilibrium)

    def adapt(increment, previous, current):
        # Resolve the curve: at most force_resolution of the peak force per step.
        change = abs(current.force - previous.force)
        allowed = loading.force_resolution * max(curve.peak_force, onset_force)
        return increment if change <= allowed else increment * max(allowed / change, 0.25)

    task = progress.start("bending", loading.max_steps)
    follow_path(
        stage,
        start,
        control,
        stepping,
        stop=curve.finished,
        on_step=on_step,
        options=options,
        stats=stats,
        max_steps=loading.max_steps,
        adapt=adapt,
        fallback=partial(_energy_release_control, stage),
        task=task,
    )
    task.close()
    records.append(record)
    final = record.last
    external_work = record.ledger.external_work_history(curve.deflection, curve.force)
    if weight is not None:
        # The weight does work as the beam sags: f_w . (u - u_start), exact (it is constant).
        external_work = external_work + np.array(curve.weight_work)
    return BendingResult(
        setup=setup,
        displacement=np.array(curve.deflection),
        force=np.array(curve.force),
        crack_opening=np.array(curve.opening),
        dissipated_energy=record.ledger.dissipated_history(),
        external_work=external_work,
        state=final.state,
        peak_damage=curve.peak_damage if curve.peak_damage is not None else final.state.damage,
        shrinkage_damage=None if shrinkage_state is None else shrinkage_state.damage,
        dissipation=record.ledger.element_dissipation(),
        displacement_field=stage.displacement(final.unknowns),
        active=stage.active,
        stages=tuple(records),
        stats=stats,
        stop_reason=curve.reason or StopReason.MAX_EVENTS,
        stop_detail=_stop_detail(curve, loading, stats),
        wall_time_s=time.perf_counter() - started,
        reaction=np.array(curve.reaction),
        weight=0.0 if weight is None else -float(weight[1::2].sum()),
    )


def _energy_release_control(stage: StageProblem, current: Equilibrium):
    """Return the energy-release control and its steps where the test's control fails.

    Where the crack opening (or the deflection) turns back, the energy released still
    grows: the path goes on under it, with steps of 1 % of the energy released so far
    up to 10 % (None before any energy is released: the control would not move).
    """
    released = current.released_energy
    if not released > 0:
        return None
    step = 0.01 * released
    return (
        EnergyReleaseControl(stage.load_pattern),
        Stepping(initial=step, maximum=10.0 * step, minimum=1e-4 * step),
    )


class _BendingCurve:
    """Force, deflection, opening and support reactions per step, with the stop criteria."""

    def __init__(self, deflection, opening, loading: ContinuumBendingLoading, *, setup, stage):
        self._deflection, self._opening, self._loading = deflection, opening, loading
        self._setup, self._stage = setup, stage
        self.deflection, self.force, self.opening = [], [], []
        self.reaction, self.weight_work = [], []
        self.peak_force = 0.0
        self.peak_damage = None
        self.reason = None

    def observe(self, equilibrium: Equilibrium) -> None:
        logger.debug(
            "bending step: deflection %.6g m, opening %.6g m, force %.6g N, %d iterations",
            self._deflection.value(equilibrium),
            self._opening.value(equilibrium),
            equilibrium.force,
            equilibrium.iterations,
        )
        self.deflection.append(self._deflection.value(equilibrium))
        self.force.append(equilibrium.force)
        self.opening.append(self._opening.value(equilibrium))
        stage = self._stage
        self.reaction.append(
            sum(support_reactions(self._setup, stage, equilibrium.evaluation.update.stress))
        )
        if np.ndim(stage.force_end):
            sag = stage.dofmap.expand(equilibrium.unknowns)
            self.weight_work.append(dot(stage.force_end, sag))
        if equilibrium.force > self.peak_force:
            self.peak_force = equilibrium.force
            self.peak_damage = equilibrium.state.damage

    def finished(self, equilibrium: Equilibrium) -> bool:
        past_peak = self.peak_force > 0 and self.force[-1] < self.peak_force
        if self.deflection[-1] >= self._loading.max_displacement:
            self.reason = StopReason.MAX_DISPLACEMENT
        elif past_peak and self.force[-1] <= self._loading.stop_force_fraction * self.peak_force:
            self.reason = StopReason.FORCE_FRACTION
        return self.reason is not None


def _stop_detail(curve: _BendingCurve, loading: ContinuumBendingLoading, stats) -> str:
    """Return the sentence saying why and where the bending stage ended."""
    force, deflection = curve.force[-1], curve.deflection[-1] * 1e3
    if curve.reason is StopReason.MAX_DISPLACEMENT:
        detail = (
            f"the deflection reached {deflection:.4g} mm (max_displacement "
            f"{loading.max_displacement * 1e3:.4g} mm) at a force of {force:.4g} N"
        )
    elif curve.reason is StopReason.FORCE_FRACTION:
        detail = (
            f"the force fell to {force:.4g} N, below {loading.stop_force_fraction:g} of its "
            f"peak {curve.peak_force:.4g} N, at a deflection of {deflection:.4g} mm"
        )
    else:
        detail = (
            f"the {loading.max_steps} steps of max_steps ran out at a deflection of "
            f"{deflection:.4g} mm and a force of {force:.4g} N"
        )
    if stats.control_switch is not None:
        detail += f"; {stats.control_switch}"
    if stats.implex_from is not None:
        detail += f"; {stats.implex_from}"
    return detail
