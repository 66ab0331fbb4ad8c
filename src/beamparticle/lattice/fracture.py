"""Event-driven quasi-static fracture of the lattice, with contact and friction.

The loading is a sequence of :class:`~beamparticle.lattice.stages.Stage` objects (for
example free shrinkage, the notch cut at rest, then a bending test), run in one loop
that keeps the cracked state. Within a stage the response of a fixed state is affine in
the load parameter (:mod:`beamparticle.lattice.stage_system`), so the solver

1. makes the contact states consistent at the current load
   (:func:`~beamparticle.lattice.active_set.contact_changes`);
2. while any beam has ``P >= 1``, applies the event of the most critical one, one per
   event, at the same load (the force drops at constant load parameter): a break, or a
   tooth of a softening law, as the beams' failure law says
   (:mod:`beamparticle.lattice.laws`, whose per-beam state holds each beam's
   thresholds);
3. otherwise finds the next event: a beam reaching ``P = 1``, a contact point opening,
   closing or starting to slip, or a limit of the stage; integrates the energies exactly
   over the affine segment; and records one point per event.

Each break, tooth or contact change is a rank-1 to rank-3 change of the stiffness,
applied to the factorisation. A singular system means something can move freely: the
motion is found (:mod:`beamparticle.lattice.mechanisms`); a small loose fragment is
released (held in place, its contacts removed) and the run goes on; a larger one stops
the run cleanly with the results so far, and ``stop_detail`` says what could move and
where (:mod:`beamparticle.lattice.free_parts`). When a test is over by its force, or by a
free motion, or by contact states that find no consistent set once the specimen has
broken through, is decided in :mod:`beamparticle.lattice.stop_rules`.

Energy bookkeeping: ``W_ext + W_eig = E_stored + E_released + D_friction + D_creep``
where ``W_ext`` is the work of the prescribed displacements and applied forces,
``W_eig`` the work of the eigenstrain (shrinkage) on the springs, ``E_stored`` the
elastic energy of beams and contacts, ``E_released`` the drop of stored energy at the
breaks and cuts (the broken beam's energy and the redistribution at fixed load) and
at contact switches that move the state to another equilibrium at fixed load,
``D_friction`` the Coulomb dissipation ``int F_t dg_p`` and ``D_creep`` the energy the
creep relaxation of stresses took (zero without creep).
"""

from __future__ import annotations

import hashlib
import io
import logging
import pickle
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from beamparticle.lattice.active_set import ContactChanges, contact_changes
from beamparticle.lattice.backends import Backend, SingularMatrixError, get_backend
from beamparticle.lattice.contact import OPEN, SLIP, STICK, ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.free_parts import FreeParts
from beamparticle.lattice.laws import BeamEvent, BrittleLaw, FailureLaw
from beamparticle.lattice.mechanisms import runaway_motion
from beamparticle.lattice.model import cell_dofs, extra_dofs
from beamparticle.lattice.springs import SpringNetwork
from beamparticle.lattice.stage_system import StageSystem, State
from beamparticle.lattice.stages import (
    EVENT_KINDS,
    Event,
    FractureResult,
    Stage,
    StageEnd,
    event_columns,
)
from beamparticle.lattice.stop_rules import (
    LoadPathWatch,
    Peak,
    force_fraction_end,
    stop_on_free_motion,
    stop_without_convergence,
)
from beamparticle.progress import NullProgress, Progress
from beamparticle.stopping import StopReason

__all__ = ["Stage", "Event", "FractureOptions", "FractureSolver", "FractureResult", "EVENT_KINDS"]

logger = logging.getLogger(__name__)

_MAX_FLIPS = 12  # state changes of one contact point at one load before it is held
# consecutive contact switches at one load, at most this plus _MAX_FLIPS per point: a
# safety limit (a held point still opens and closes, so switches can cycle; the cycles
# are caught sooner by _CYCLE_RETURNS)
_MAX_CONTACT_ITERATIONS = 200
#: times the contact states at one load (since the last break) may come back to one they
#: had, with the same points held, before the run stops. A cycle of friction flips ends
#: when its points are held (after _MAX_FLIPS flips each: the held points are part of
#: the states), so a state that comes back more often than that is a cycle the holds
#: cannot end: a held point still opens in tension and closes when penetrated
_CYCLE_RETURNS = _MAX_FLIPS
#: contact iterations at one state that switch the most tensile point first; later ones
#: follow the least-index rule, whose sequence ends (see `contact_changes`)
_TENSION_FIRST_ITERATIONS = 50
#: a breaking beam whose failure index exceeds 1 by less than this is at its strength
_AT_STRENGTH = 1e-9
#: a solved state that moves a cell by more than this fraction of the lattice's
#: smallest side is taken for a free motion (see `FractureSolver._bounded`)
_NEAR_MECHANISM_DISPLACEMENT = 1.0


def _digest(part) -> bytes:
    """A hash of an object's pickle (its content)."""
    return hashlib.blake2b(pickle.dumps(part, protocol=5), digest_size=16).digest()


def _pickled(state, persistent_id) -> bytes:
    """`state` pickled, the objects that `persistent_id` names replaced by their names."""
    stream = io.BytesIO()
    pickler = pickle.Pickler(stream, protocol=5)
    pickler.persistent_id = persistent_id
    pickler.dump(state)
    return stream.getvalue()


@dataclass(frozen=True)
class FractureOptions:
    """Numerical settings of the event-driven solver (none changes the physics).

    Attributes
    ----------
    backend : Backend or str
        Factorisation backend or its name (``"auto"``, ``"cholmod"``, ``"superlu"``).
    max_events : int
        Safety limit on the number of recorded events.
    refactor_after : int
        Modified factor columns after which the matrix is factorised afresh.
    resync_every : int
        Incremental updates of the solution between two full solves.
    max_fragment_fraction : float
        Loose fragments cut off by cracks are released (held in place, their contacts
        removed) while they make up at most this fraction of the cells; a larger part
        that can move stops the run (a mechanism).
    """

    backend: Backend | str = "auto"
    max_events: int = 200_000
    refactor_after: int = 6000
    resync_every: int = 50
    max_fragment_fraction: float = 0.02


class FractureSolver:
    """Event-driven fracture of a lattice with contact and friction.

    Parameters
    ----------
    lattice : Lattice
        The lattice (:class:`~beamparticle.lattice.model.Lattice`).
    criterion : FailureCriterion
        Beam failure criterion (thresholds per beam or shared): the thresholds of the
        beams' first events.
    contact_law : ContactLaw
        Friction coefficient and penalty factors of broken facets.
    extra_bodies : tuple of str, optional
        Names of rigid bodies beyond the cells (plates), three DOFs each after the
        cells' 3 n: body q owns DOFs ``3 n + 3 q + (0, 1, 2)`` (ux, uy, theta).
    beam_eigenstrain : ndarray, optional
        (m,) axial eigenstrain of each beam at eigenstrain multiplier 1 (shrinkage).
    initially_broken : ndarray, optional
        Beams broken before loading (pre-cut cracks): their facets start as open contacts.
    body_force : ndarray, optional
        (N,) body force on the DOFs (N), the weight of the cells: it acts with a
        multiplier that starts at 0 and follows each stage's ``body_rate``.
    foundation : Foundation, optional
        Springs tying DOFs to the fixed ground (the substrate under a drying skin,
        :mod:`beamparticle.lattice.skin`). A spring on the rotation of an extra body is
        its hinge (a hinged plate, :mod:`beamparticle.lattice.plates`): when a contact
        switch leaves the body touching at one point or none, the hinge's rest angle
        moves to the body's turn then, so that a plate letting go of the specimen keeps
        its turn.
    failure_law : FailureLaw, optional
        What a beam reaching its criterion does (:mod:`beamparticle.lattice.laws`):
        :class:`~beamparticle.lattice.laws.BrittleLaw` (the default) breaks it at once,
        :class:`~beamparticle.lattice.laws.SawtoothLaw` softens it tooth by tooth (a
        ``soften`` event each) and removes it at its last. Its per-beam state is part of
        the solver's state (and of its checkpoints).
    options : FractureOptions, optional
        Numerical settings (backend, limits, resynchronisation).
    progress : Progress, optional
        Progress reporter.
    observer : callable, optional
        ``observer(event, u, intact)`` called at every recorded :class:`Event`, with the
        displacements and the intact beams then (before the break of a break event),
        for snapshots.
    """

    def __init__(
        self,
        lattice,
        criterion: FailureCriterion,
        contact_law: ContactLaw,
        *,
        extra_bodies: tuple[str, ...] = (),
        beam_eigenstrain=None,
        initially_broken=None,
        body_force=None,
        foundation=None,
        failure_law: FailureLaw | None = None,
        options: FractureOptions | None = None,
        progress: Progress | None = None,
        observer=None,
    ):
        options = options or FractureOptions()
        self.lattice = lattice
        self.criterion = criterion
        self.law = contact_law
        self.extra_bodies = tuple(extra_bodies)
        self.n_dofs = lattice.n_dofs + 3 * len(self.extra_bodies)
        self.options = options
        backend = options.backend
        self.backend = get_backend(backend) if isinstance(backend, str) else backend
        self.progress = progress or NullProgress()
        self.observer = observer
        self.network = SpringNetwork(
            lattice, contact_law, self.n_dofs, beam_eigenstrain, foundation=foundation
        )
        if initially_broken is not None:
            self.network.remove_beams(np.unique(initially_broken), contact=True)
        self.u = np.zeros(self.n_dofs)
        self.eta = 0.0
        self.body_force = None if body_force is None else np.asarray(body_force, dtype=float)
        self.body_factor = 0.0
        self.work_external = self.work_eigen = self.released = self.friction = 0.0
        self.contact_released = 0.0  # the part of `released` given up at contact switches
        self.softening_released = 0.0  # the part of `released` given up at soften events
        # what the softening and breaking beams gave up themselves (the rest of the
        # released energy is the redistribution at a fixed load: a snap-back's surplus)
        self.beam_dissipated = 0.0
        #: (m,) the same for each beam (J): where the dissipation lies
        self.beam_dissipated_each = np.zeros(lattice.n_beams)
        self.failure_law = failure_law if failure_law is not None else BrittleLaw()
        #: the law's state on this lattice: the thresholds of each beam's next event
        self._failure = self.failure_law.on(lattice, criterion)
        self._pending_kind = "break"
        self._stages_done: list[str] = []  # the names of the stages run
        self.creep = 0.0
        self.broken_order: list[int] = []
        self.broken_stage: list[str] = []
        self.events: list[Event] = []
        self.stop_reason: StopReason | None = None
        self.stop_detail = ""
        self.contact_holds = 0
        self.free_parts = FreeParts(lattice, self.extra_bodies, options.max_fragment_fraction)
        self._stage_fields: dict = {}
        self._peak_states: dict = {}
        self._solves = self._factorizations = 0
        self._flip_load = None
        self._flip_count = np.zeros(0, dtype=int)
        self._seen_load = None  # the contact states met at one load (cycle watch)
        self._seen: dict[bytes, int] = {}
        self._system: StageSystem | None = None
        self._peak = Peak()
        self._peak_state = None
        self._pending_release = None
        self._load_path_watch = LoadPathWatch(self.network, self.backend)
        self._initial_rate = 0.0
        x0, y0, x1, y1 = lattice.specimen.bounds
        #: no cell of a state moves further than this (m, see `_bounded`)
        self._displacement_bound = _NEAR_MECHANISM_DISPLACEMENT * min(x1 - x0, y1 - y0)
        # the hinges: (extra body, its position in the foundation's DOFs)
        self._hinges: list[tuple[int, int]] = []
        if foundation is not None:
            for position, dof in enumerate(self.network.foundation.dofs):
                body, component = divmod(int(dof) - lattice.n_dofs, 3)
                if body >= 0 and component == 2:
                    self._hinges.append((body, position))

    @property
    def intact(self) -> np.ndarray:
        """(m,) whether each beam is intact."""
        return self.network.intact

    @property
    def contacts(self):
        """The contact points (broken facets, plates) and their states."""
        return self.network.contacts

    def _stop(self, reason: StopReason, detail: str) -> bool:
        """Record why the run ends; return False (the stage loop's "stop")."""
        self.stop_reason, self.stop_detail = reason, detail
        logger.info("stopped (%s): %s", reason, detail)
        return False

    # ------------------------------------------------------------------ driver
    def run(
        self, stages: list[Stage], *, after_stage: Callable[[Stage], None] | None = None
    ) -> FractureResult:
        """Run the stages in order and return the result (also when stopped early).

        The stages that a solver given a :meth:`resume` has run are not run again (they
        must be the first of `stages`). `after_stage(stage)` is called when a stage is
        over (also when it stopped the run), where :meth:`checkpoint` may be taken.
        """
        done = self._stages_done
        if [stage.name for stage in stages[: len(done)]] != done:
            raise ValueError(f"the run has done the stages {done}, not the first of these")
        with threadpool_limits(1, user_api="blas"):
            try:
                for stage in stages[len(done) :]:
                    if self.stop_reason is not None:
                        break
                    going_on = self._run_stage(stage)
                    self._stages_done.append(stage.name)
                    if after_stage is not None:
                        after_stage(stage)
                    if not going_on:
                        break
            except SingularMatrixError as error:
                self._stop_on_mechanism(error)
        if self.stop_reason is None:
            self._stop(stages[-1].end_reason, f"the end of stage {stages[-1].name}")
        return self._result()

    # ------------------------------------------------------------------ checkpoints
    def fingerprint(self, stages: list[Stage]) -> str:
        """A hash (32 hex digits) of what running `stages` from the start depends on.

        Two solvers with the same fingerprint go through the same states on these
        stages: the lattice, the laws, the eigenstrains, the options and the stages.
        The body force counts only if a stage loads it (its ``body_rate``). Taken
        before :meth:`run`, and before :meth:`checkpoint` and :meth:`resume`.
        """
        if self.events:
            raise ValueError("a fingerprint is taken before the run")
        # the large parts that the inputs fix, which a checkpoint refers to by name
        self._fixed_parts = {name: (part, _digest(part)) for name, part in self._large_parts()}
        state = self._checkpointed_state()
        if not any(stage.body_rate for stage in stages):
            state.pop("body_force")
        by_content = {id(part): digest for part, digest in self._fixed_parts.values()}
        return hashlib.blake2b(
            _pickled((state, stages), lambda obj: by_content.get(id(obj))), digest_size=16
        ).hexdigest()

    def checkpoint(self) -> bytes:
        """The state of the run between two stages (in `run`'s `after_stage`), as bytes.

        :meth:`resume` on a solver built with the same inputs (the same
        :meth:`fingerprint`) goes on from it: the rest of its run is the same, bit for
        bit, as if it had run these stages itself. The lattice and the network's
        operators that the run left as they were are not in it, only their names.
        """
        state = self._checkpointed_state()
        state.pop("body_force")
        named = {
            id(part): name
            for name, (part, digest) in self._fixed_parts_or_raise().items()
            if _digest(part) == digest
        }
        return _pickled(state, lambda obj: named.get(id(obj)))

    def resume(self, checkpoint: bytes) -> None:
        """Take the state of `checkpoint` (:meth:`checkpoint`): :meth:`run` goes on from
        it. This solver keeps its own reporters and body force."""
        parts = self._fixed_parts_or_raise()
        unpickler = pickle.Unpickler(io.BytesIO(checkpoint))
        unpickler.persistent_load = lambda name: parts[name][0]
        self.__dict__.update(unpickler.load())

    def _checkpointed_state(self) -> dict:
        """The solver's attributes but its reporters and the stage's factorisation."""
        if self._system is not None:  # the counts of the stage over
            self._solves += self._system.n_solves
            self._factorizations += self._system.n_factorizations
            self._system = None
        return {
            name: value
            for name, value in self.__dict__.items()
            if name not in ("progress", "observer", "_system", "_fixed_parts")
        }

    def _large_parts(self):
        """(name, object): the lattice and the arrays and matrices of the network."""
        yield "lattice", self.lattice
        for name, value in vars(self.network).items():
            if isinstance(value, np.ndarray | sp.spmatrix | sp.sparray) or name == "facet_points":
                yield f"network.{name}", value

    def _fixed_parts_or_raise(self) -> dict:
        parts = getattr(self, "_fixed_parts", None)
        if parts is None:
            raise ValueError("take the solver's fingerprint first")
        return parts

    def _stop_on_mechanism(self, error: SingularMatrixError) -> None:
        """Stop on a free motion (:func:`~beamparticle.lattice.stop_rules.stop_on_free_motion`)."""
        stage = self._stage
        broke_here = bool(self.broken_stage) and self.broken_stage[-1] == stage.name
        last = self.events[-1] if self.events else None
        self._stop(
            *stop_on_free_motion(stage, self._peak, last, broke_here=broke_here, error=error)
        )

    def _stop_without_convergence(self, why: str) -> bool:
        """Stop where no next state is found (`why`): over if the specimen has broken
        through, else failed
        (:func:`~beamparticle.lattice.stop_rules.stop_without_convergence`)."""
        stage = self._stage
        return self._stop(
            *stop_without_convergence(
                stage,
                self._peak,
                broke_here=bool(self.broken_stage) and self.broken_stage[-1] == stage.name,
                path_start=self._load_path_watch.start,
                path_stiffness=self._load_path,
                why=why,
            )
        )

    def _start_stage(self, stage: Stage) -> State:
        """Relax, cut, connect and factorise for `stage`; return its first solution."""
        network = self.network
        self._failure.start_stage(stage.threshold_factor)
        if stage.eigenstrain is not None:  # a new pattern from the eigenstrain reached
            network.rebase_eigenstrain(self.eta, stage.eigenstrain)
            self.eta = 0.0
        if stage.relax is not None and stage.relax != 1.0:
            before = network.stored_energy(network.forces(self.u, self.eta))
            network.relax(self.u, self.eta, stage.relax)
            self.creep += before - network.stored_energy(network.forces(self.u, self.eta))
        cut = stage.remove_beams is not None and len(stage.remove_beams)
        cells = np.zeros(0, dtype=np.int64) if stage.remove_cells is None else stage.remove_cells
        before = network.stored_energy(network.forces(self.u, self.eta))
        if cut:
            network.remove_beams(stage.remove_beams, contact=False)
        if len(cells):
            self._remove_contacts(network.contacts.touching(cell_dofs(cells)))
        if stage.contacts is not None:
            closed = np.where(stage.contacts.friction > 0, STICK, SLIP)
            for status in (STICK, SLIP):
                part = stage.contacts.subset(closed == status)
                if len(part):
                    network.add_contacts(part, self.u, self.eta, status=status)
        if self._system is not None:
            self._solves += self._system.n_solves
            self._factorizations += self._system.n_factorizations
        self._system = self._stage_system(stage)
        state = self._system.solve_full()
        # the energy of the material cut away
        self.released += before - network.stored_energy(state.forces(0.0))
        return state

    def _stage_system(self, stage: Stage) -> StageSystem:
        """Factorise the system of `stage`, releasing what can move freely from the start."""
        for _ in range(10):
            held = self.free_parts.held_dofs()
            try:
                return StageSystem(
                    self.network,
                    stage,
                    self.u,
                    self.eta,
                    backend=self.backend,
                    held_dofs=held,
                    body_force=self.body_force,
                    body_start=self.body_factor,
                    refactor_after=self.options.refactor_after,
                    resync_every=self.options.resync_every,
                )
            except SingularMatrixError as error:
                prescribed = np.union1d(np.asarray(stage.prescribed, dtype=np.int64), held)
                self._release(error, prescribed, 0.0)
        raise SingularMatrixError("the stage cannot be held: it kept finding free parts")

    def _release(self, error: Exception, prescribed: np.ndarray, lam: float) -> np.ndarray:
        """Release the small parts that can move freely; return their DOFs to hold
        (:meth:`~beamparticle.lattice.free_parts.FreeParts.release`)."""
        return self.free_parts.release(
            self.network,
            error,
            prescribed,
            lam,
            load_body=self._stage.load_body,
            remove_contacts=self._remove_contacts,
        )

    def _load_path(self) -> float:
        """The specimen's stiffness under the loading plate (N/m), the plate taken away;
        kept until a beam breaks, a fragment is released or contact points are added."""
        key = (len(self.broken_order), len(self.free_parts.cells), len(self.contacts))
        return self._load_path_watch.stiffness(
            key, self._system.prescribed, extra_dofs(self.lattice, [self._stage.load_body])
        )

    def _test_ended(self, state: State, lam: float) -> str | None:
        """Whether the test is over by its force: the stop detail, or None
        (:func:`~beamparticle.lattice.stop_rules.force_fraction_end`)."""
        stage, system = self._stage, self._system
        return force_fraction_end(
            stage,
            self._peak,
            system.force(state, lam),
            lam,
            broke=bool(self.broken_order),
            path_start=self._load_path_watch.start,
            plate_resists=lambda: (
                self._loaded()
                and system.force_rate(state) > stage.stop_force_fraction * self._initial_rate
            ),
            path_stiffness=self._load_path,
        )

    def _plate_pulls(self, state: State, lam: float) -> bool:
        """Whether, under crack-opening control, holding the opening at `lam` needs the
        loading plate to pull (a force below zero, beyond round-off)."""
        stage, system = self._stage, self._system
        return (
            stage.control is not None
            and stage.load_body is not None
            and system.force(state, lam) < -system.force_floor
        )

    def _opening_catches_up(self, state: State, lam: float) -> tuple[State, float | None]:
        """The state where the loading plate rests at zero force, and its load parameter.

        A break (or a tooth) can let the crack open by itself beyond the controlled
        opening, driven by residual stresses (a notch cut after drying leaves its tip at
        its strength): holding the opening would then need the plate to pull, which a
        plate pressing on the specimen cannot. The machine backs off instead: the force
        falls to zero and the opening is whatever the specimen takes without the plate,
        then the test waits until the controlled opening catches up with it (as the
        displacement control waits for a plate that lost contact). For the present beams
        and contact states the solution is affine in the load parameter, so that state
        is the one at ``lam* = -P_a / P_b``, where the force ``P_a + lam P_b`` is zero:
        the run goes on from there. Returns the state made complete, and ``lam*``, or
        None when the force does not grow with the opening or ``lam*`` is not inside
        the stage (the plate then lets go, as before: a free motion).

        The energy the jump gives up is the stored energy's fall (no external work: the
        plate's force is zero at the end, and inside an avalanche the avalanche counts
        it, as for a break); it goes with the contact switches outside an avalanche.
        """
        if not state.complete:
            state = self._guarded(state, lam, None)
        if not state.load_b > 0:
            return state, None
        caught_up = -state.load_a / state.load_b
        if not lam < caught_up < self._stage.end:
            return state, None
        if self._pending_release is None:
            jump = self.network.stored_energy(state.forces(lam)) - self.network.stored_energy(
                state.forces(caught_up)
            )
            self.released += jump
            self.contact_released += jump
        return state, caught_up

    def _loaded(self) -> bool:
        """Whether the stage's loading body touches the specimen (True if it has none)."""
        body = self._stage.load_body
        if body is None:
            return True
        c = self.contacts
        return bool(np.any(c.status[c.touching(extra_dofs(self.lattice, [body]))] != OPEN))

    def _remove_contacts(self, positions: np.ndarray) -> None:
        """Delete contact points (material cut away, a fragment released)."""
        if len(positions):
            self.network.contacts.remove(positions)
            self._flip_load = None  # the positions of the points changed

    def _run_stage(self, stage: Stage) -> bool:
        """Run one stage; return False if the run must stop."""
        self._stage = stage
        lam = 0.0
        state = self._start_stage(stage)
        system = self._system
        self._peak = Peak()  # the largest force of the stage and its load parameter
        self._peak_state = None
        # the stiffness of the stage at its start: a force that grows again at a good
        # part of it (a plate catching up with a specimen that sagged away) is no tail
        self._initial_rate = abs(system.force_rate(state)) if state.complete else 0.0
        self._load_path_watch.reset()
        if stage.stop_force_fraction and stage.load_body is not None:
            self._load_path_watch.start = self._load_path()
        self._record("start", state, lam)
        self._pending_release = None
        iterations = stalled = 0
        # the stage's end is the total: its displacement, opening or shrinkage multiplier
        task = self.progress.start(stage.name, total=stage.end if stage.end > 0 else None)
        try:
            while True:
                if len(self.events) >= self.options.max_events:
                    return self._stop(
                        StopReason.MAX_EVENTS,
                        f"{self.options.max_events} events recorded, the safety limit",
                    )
                if self._plate_pulls(state, lam):
                    state, caught_up = self._opening_catches_up(state, lam)
                    if caught_up is not None:
                        lam = caught_up
                        continue
                changes = self._contact_changes(
                    state, lam, tension_first=iterations < _TENSION_FIRST_ITERATIONS
                )
                if changes is not None:
                    iterations += 1
                    returns = self._returns_of_contact_states()
                    if returns > _CYCLE_RETURNS or iterations > (
                        _MAX_CONTACT_ITERATIONS + _MAX_FLIPS * len(self.contacts)
                    ):
                        detail = ""
                        if returns > _CYCLE_RETURNS:
                            detail = (
                                f" (they came back to the same states {_CYCLE_RETURNS} "
                                "times, the same points held: a cycle)"
                            )
                        return self._stop_without_convergence(
                            f"the contact states found no consistent set at load {lam:.6g}"
                            + detail
                        )
                    outside_cascade = self._pending_release is None
                    if outside_cascade:
                        energy = self.network.stored_energy(state.forces(lam))
                        released = self.released
                    # after two, one point at a time (Murty least index)
                    state = self._switch(state, lam, changes, together=iterations <= 2)
                    if outside_cascade and self._pending_release is None:
                        # a switch that moves the state to another equilibrium at this
                        # load (a point that slips or opens and lets the rest run) gives
                        # up energy as a break does (a cascade counts its own)
                        # (all of it: also what a fragment released on the way took)
                        jump = energy - self.network.stored_energy(state.forces(lam))
                        self.released = released + jump
                        self.contact_released += jump
                    continue
                iterations = 0
                critical = self._most_critical(state, lam)
                if critical is not None:
                    energy = self.network.stored_energy(state.forces(lam))
                    # the first break of a cascade is often the only one: solve its rate
                    # with it (one solve of two columns, not a solve and a completion)
                    first = self._pending_release is None and state.complete
                    if self._pending_release is not None:
                        self._add_cascade_release(self._pending_release - energy)
                    self._pending_release = energy
                    event = self._failure.next_event(critical)
                    self._pending_kind = event.kind
                    self._record_break(state, lam, critical, energy, event)
                    change = partial(self._change_beam, critical, event)
                    state = self._guarded(state, lam, change, complete=first)
                    task.update(
                        lam,
                        events=len(self.events),
                        force=system.force(state, lam),
                        broken=len(self.broken_order),
                    )
                    continue
                if not state.complete:
                    # the cascade at this load is over: the rates decide what comes next
                    state = self._guarded(state, lam, None)
                    continue
                if self._pending_release is not None:
                    energy = self.network.stored_energy(state.forces(lam))
                    self._add_cascade_release(self._pending_release - energy)
                    self._pending_release = None
                    self._record("settled", state, lam, energy=energy)
                self._commit_plastic_slip(state, lam)
                ended = self._test_ended(state, lam)
                if ended is not None:
                    self._record("stop", state, lam)
                    return self._stop(StopReason.FORCE_FRACTION, ended)
                lam_next, kind = self._next_event(state, lam)
                stalled = stalled + 1 if lam_next <= lam else 0
                if stalled > 1000:
                    return self._stop_without_convergence(
                        f"1000 events in a row at load {lam:.6g} without progress"
                    )
                self._integrate(state, lam, lam_next)
                lam = lam_next
                if kind in ("end", "limit"):
                    self._commit_plastic_slip(state, lam)
                    self._record("end", state, lam)
                    if kind == "limit":
                        return self._stop(
                            StopReason.MAX_DISPLACEMENT,
                            f"the displacement reached its limit {stage.max_displacement:g} m",
                        )
                    return True
                if kind == "contact":
                    self._record("contact", state, lam)
                # "past peak": the loop checks the force-fraction stop at this load
                task.update(
                    lam,
                    events=len(self.events),
                    force=system.force(state, lam),
                    broken=len(self.broken_order),
                )
        finally:
            self.u = state.u(lam)
            self.eta = system.eta_start + lam * system.eta_rate
            self.body_factor = system.body_start + lam * system.body_rate
            self._stage_fields[stage.name] = self._stage_end(self.u, self.eta)
            if self._peak_state is not None:
                u, intact, status, law_state = self._peak_state
                self._peak_states[stage.name] = self._state_at(
                    u, intact, status, self.eta, law_state=law_state
                )
            task.close()

    def _switch(
        self, state: State, lam: float, changes: ContactChanges, *, together: bool = True
    ) -> State:
        """Switch contact points to new states and solve (see :meth:`_guarded`).

        Several points switched together can leave free what each switch alone would not
        (the points of all three plates opening at once when an avalanche springs the
        beam back): the points are then put back and the first half of them switched
        (and so on down to one), the others following from the new state; a single
        point whose switch leaves a free motion has it released or reported
        (:meth:`_guarded`). Not `together`: one point at a time from the start, save that
        a point whose switch alone leaves a free motion is switched with the other
        changes (and their halves) before it is taken for a mechanism.
        """
        system = self._system
        complete = state.complete

        def switch(change: ContactChanges):
            return partial(
                system.switch_contacts,
                change.points,
                change.status,
                change.slip_sign,
                change.plastic_slip,
            )

        def attempt(trial: ContactChanges, state: State) -> tuple[State | None, State]:
            """The state solved after `trial`, or None and the state restored before it."""
            c, points = self.contacts, trial.points
            before = (c.status[points].copy(), c.slip_sign[points].copy())
            before += (c.plastic_slip[points].copy(),)
            references = None
            try:
                switch(trial)()
                references = self._follow_hinges(trial, state, lam)
                return (system.solve_complete() if complete else system.solve_at(lam)), state
            except SingularMatrixError:
                if references is not None:
                    self.network.foundation.reference[:] = references
                logger.info(
                    "at load %g, %d contact point(s) switched leave a free motion: switching %s",
                    lam,
                    len(points),
                    "the first half of them" if len(points) > 1 else "it with the others",
                )
                return None, system.restore_contacts(points, *before)

        trial = changes
        if not together and len(changes.points) > 1:
            # a point whose switch alone leaves a free motion (the last point of a
            # support opening as the beam settles on another) goes with the others
            solved, state = attempt(changes.first(), state)
            if solved is not None:
                return solved
        while len(trial.points) > 1:
            solved, state = attempt(trial, state)
            if solved is not None:
                return solved
            trial = trial.first(len(trial.points) // 2)

        def switch_one():
            switch(trial)()
            self._follow_hinges(trial, state, lam)

        return self._guarded(state, lam, switch_one, complete=complete)

    def _follow_hinges(self, trial: ContactChanges, state: State, lam: float):
        """Move the rest angle of each hinge whose body `trial` left touching the specimen
        at one point or none to the body's turn in `state` at `lam`; return the
        references before, or None if none moved.

        A hinged plate on one point, or none, is free to turn (nothing holds its turn
        but its hinge spring): it keeps the turn it had instead of springing back to
        square (which would bring it down on the beam on a corner), and it still tips
        under a load off its hinge, until it bears on a second point.
        """
        if not self._hinges:
            return None
        c = self.contacts
        switched = c.dofs[trial.points]
        foundation = self.network.foundation
        u = None
        positions, angles = [], []
        for body, position in self._hinges:
            dofs = extra_dofs(self.lattice, [body])
            if not np.isin(switched, dofs).any():
                continue
            if np.count_nonzero(c.status[c.touching(dofs)] != OPEN) > 1:
                continue
            u = state.u(lam) if u is None else u
            angle = u[foundation.dofs[position]]
            if angle != foundation.reference[position]:
                positions.append(position)
                angles.append(angle)
        if not positions:
            return None
        references = foundation.reference.copy()
        self._system.move_ground_reference(np.array(positions), np.array(angles))
        return references

    def _guarded(self, state: State, lam: float, change, *, complete: bool = False) -> State:
        """Apply `change` (or complete the state if None) and solve; release loose fragments.

        With `complete` the new state is solved with its rates (one solve of all columns),
        otherwise at the current load only.

        A singular system after a break or contact change means something can move
        freely. The motions are found; small fragments are released (their DOFs held,
        their contact points removed, so that they support nothing) and free plates held,
        and the state is solved afresh. A larger moving part raises
        :class:`SingularMatrixError` naming it, which stops the run.
        """
        system = self._system
        try:
            if change is None:
                return system.complete(lam)
            change()
            return self._bounded(
                system.solve_complete() if complete else system.solve_at(lam), lam
            )
        except SingularMatrixError as error:
            u = state.u(lam)
            eta = system.eta_start + lam * system.eta_rate
            energy = self.network.stored_energy(self.network.forces(u, eta))
            dofs = self._release(error, system.prescribed, lam)
            system.hold(dofs, u[dofs])
            solved = system.solve_full()
            if self._pending_release is None:
                # the energy of the contacts taken away with the fragments, and what the
                # state gave up re-equilibrating (in a cascade, the cascade counts it)
                self.released += energy - self.network.stored_energy(solved.forces(lam))
            return solved

    def _bounded(self, state: State, lam: float) -> State:
        """Return `state`, or raise :class:`RunawayMotionError` if at `lam` it moves a cell
        further than the lattice's smallest side beyond the largest prescribed
        displacement (:func:`runaway_motion`): a free motion, handled as one
        (:meth:`_guarded`).

        It checks the states of one change (a break, one contact point switched), not
        the trials of many points switched together, which the next switches correct:
        on a beam broken through after 7 days of drying two such trials moved it by
        3.1 m, and the switches after them found a consistent state. After a dried beam
        broke through, the states of thousands of one-point switches moved its halves
        by 1 to 17 m, held only by the hinge springs of the plates, before a pivot
        flagged the free motion."""
        u = state.u(lam)
        prescribed = self._system.prescribed
        driven = float(np.abs(u[prescribed]).max()) if prescribed.size else 0.0
        error = runaway_motion(self.network, u, self._displacement_bound + driven)
        if error is not None:
            raise error
        return state

    # ------------------------------------------------------------------ beams
    def _most_critical(self, state: State, lam: float) -> int | None:
        """The intact beam with the largest failure index, if that index is at least 1.

        Broken beams carry no force, so their index is zero: no need to leave them out.
        """
        mode_forces = state.forces_a.beam
        if state.complete:
            mode_forces = mode_forces + lam * state.forces_b.beam
        index = self._failure.criterion.index(*self.network.beam_measures_of(mode_forces))
        beam = int(np.argmax(index))
        return beam if index[beam] >= 1.0 and self.intact[beam] else None

    def _change_beam(self, beam: int, event: BeamEvent) -> None:
        """Apply `event` to `beam`: remove it (a break: its facet becomes a contact point)
        or scale its stiffness (a tooth); the failure law's state then follows it."""
        if event.removes:
            self.broken_order.append(beam)
            self.broken_stage.append(self._stage.name)
            self._system.remove_beam(beam)
        else:
            self._system.soften_beam(beam, event.stiffness_ratio)
        self._failure.advance(beam, event)

    def _add_cascade_release(self, energy: float) -> None:
        """Count what the last break or soften event of a cascade gave up, by its kind."""
        self.released += energy
        if self._pending_kind == "soften":
            self.softening_released += energy

    # ------------------------------------------------------------------ contacts
    def _contact_changes(
        self, state: State, lam: float, *, tension_first: bool = False
    ) -> ContactChanges | None:
        if len(self.contacts) == 0:
            return None
        flips = self._flips_at(lam)
        changes, held_wanted = contact_changes(
            self.contacts,
            state.contact_values(),
            lam,
            force_floor=self._system.force_floor,
            gap_floor=self._system.gap_floor,
            held=flips >= _MAX_FLIPS,
            tension_first=tension_first,
        )
        # a point flipping back and forth at one load has no consistent rate state
        # (friction is not associated): it keeps its state until the load moves on
        self.contact_holds += int(held_wanted)
        if changes is not None:
            flips[changes.points] += 1
        return changes

    def _returns_of_contact_states(self) -> int:
        """How often the contact points have had their present states at this load.

        The states (open, stick or slip, slip directions, and which points are held)
        since the last break, at the load of the flip count (:meth:`_flips_at`, called
        just before); a state that comes back again and again is a cycle of the
        switches (the held points still open and close), which no number of switches
        ends.
        """
        c = self.contacts
        key = (self._flip_load, len(c))
        if self._seen_load != key:
            self._seen_load, self._seen = key, {}
        digest = hashlib.blake2b(digest_size=16)
        for part in (c.status, c.slip_sign, self._flip_count >= _MAX_FLIPS):
            digest.update(np.ascontiguousarray(part).tobytes())
        state = digest.digest()
        self._seen[state] = self._seen.get(state, 0) + 1
        return self._seen[state] - 1

    def _flips_at(self, lam: float) -> np.ndarray:
        """Number of state changes of each contact point at load `lam` since the last break
        (reset as lam moves or a beam breaks: a break makes another system, whose
        consistent contact states are new; in an avalanche of many breaks at one load a
        plate point may rightly open and close again many times)."""
        n = len(self.contacts)
        key = (lam, len(self.broken_order))
        if self._flip_load != key:
            self._flip_load, self._flip_count = key, np.zeros(n, dtype=int)
        elif len(self._flip_count) < n:  # points created by breaks at this load
            self._flip_count = np.pad(self._flip_count, (0, n - len(self._flip_count)))
        return self._flip_count

    def _commit_plastic_slip(self, state: State, lam: float) -> None:
        """Store the plastic slip reached by slipping points (they stay slipping)."""
        c = self.contacts
        slip = np.flatnonzero(c.status == SLIP)
        if slip.size:
            slide = state.forces_a.slide[slip] + lam * state.forces_b.slide[slip]
            force = state.forces_a.tangential[slip] + lam * state.forces_b.tangential[slip]
            c.plastic_slip[slip] = slide - force / c.tangential_stiffness[slip]

    # ------------------------------------------------------------------ events
    def _next_event(self, state: State, lam: float) -> tuple[float, str]:
        """Return ``(lam_next, kind)`` of the next event after `lam`."""
        stage = self._stage
        best = (stage.end, "end")
        # broken beams carry no force: they never reach the threshold
        strain, rotation = self.network.beam_measures(state.forces_a, state.forces_b)
        found = self._failure.criterion.first_crossing(strain, rotation, lam, best[0])
        if found is not None:
            best = (found[0], "break")
        c = self.contacts
        if len(c):
            values = state.contact_values()
            mu = c.friction
            n_a, n_b = values.normal
            t_a, t_b = values.tangential
            stick = c.status == STICK
            guards = (
                (c.status == OPEN, values.gap),
                (c.status != OPEN, values.normal),
                (stick, (mu * n_a - t_a, mu * n_b - t_b)),
                (stick, (mu * n_a + t_a, mu * n_b + t_b)),
            )
            for mask, (a, b) in guards:
                index = np.flatnonzero(mask & (b < 0))
                if index.size:
                    roots = -a[index] / b[index]
                    first = float(np.min(np.where(roots > lam, roots, np.inf)))
                    if first < best[0]:
                        best = (first, "contact")
        if stage.max_displacement is not None and stage.displacement_measure is not None:
            d = np.asarray(stage.displacement_measure)
            rate = float(d @ state.u_b)
            if rate > 0:
                limit = (stage.max_displacement - float(d @ state.u_a)) / rate
                if lam < limit < best[0]:
                    best = (limit, "limit")
        past = stage.post_peak_factor * self._peak.load
        if stage.stop_force_fraction and self._peak.force > 0 and lam < past < best[0]:
            best = (past, "past peak")  # where the force-fraction stop starts to apply
        return best

    def _integrate(self, state: State, lam0: float, lam1: float) -> None:
        """Add the exact work and dissipation of the affine segment ``[lam0, lam1]``."""
        span = lam1 - lam0
        if span <= 0:
            return
        system = self._system
        middle = 0.5 * (lam0 + lam1)
        reaction = state.reaction_a + middle * state.reaction_b
        self.work_external += float(reaction @ system.prescribed_rate) * span
        if self._stage.force_pattern is not None:
            load = state.load_a + middle * state.load_b
            self.work_external += load * float(system.pattern @ state.u_b) * span
        if self.body_force is not None:
            factor = system.body_start + middle * system.body_rate
            self.work_external += factor * float(system.body @ state.u_b) * span
        if system.eta_rate:
            beam = state.forces_a.beam + middle * state.forces_b.beam
            normal = state.forces_a.normal + middle * state.forces_b.normal
            conjugate = float(beam @ self.network.beam_eigen) + float(normal @ self.contacts.eigen)
            self.work_eigen -= conjugate * system.eta_rate * span
        c = self.contacts
        slip = np.flatnonzero(c.status == SLIP)
        if slip.size:
            t_a, t_b = state.forces_a.tangential[slip], state.forces_b.tangential[slip]
            rate = state.forces_b.slide[slip] - t_b / c.tangential_stiffness[slip]
            self.friction += float(np.sum((t_a + middle * t_b) * rate)) * span

    # ------------------------------------------------------------------ records
    def _record_break(
        self, state: State, lam: float, beam: int, energy: float, event: BeamEvent
    ) -> None:
        """Record the `event` of `beam` (a break or a tooth), with the terms of its
        failure index and what the beam itself gives up (:meth:`BeamEvent.dissipated`).

        The state is stable when the beam is just at its strength (``P = 1`` to
        round-off: reached by loading); a beam above it (inside an avalanche, or at the
        start of a stage) marks a state the test passes through but could not hold.
        """
        modes = slice(3 * beam, 3 * beam + 3)
        mode_forces = state.forces_a.beam[modes]
        if state.complete:
            mode_forces = mode_forces + lam * state.forces_b.beam[modes]
        forces = np.zeros(3 * self.lattice.n_beams)
        forces[modes] = mode_forces
        strain, rotation = (part[beam] for part in self.network.beam_measures_of(forces))
        strain_term, rotation_term = self._failure.criterion.terms([strain], [rotation], [beam])
        own = event.dissipated(0.5 * mode_forces**2 / self.network.active_stiffness[modes])
        self.beam_dissipated += own
        self.beam_dissipated_each[beam] += own
        self._record(
            event.kind,
            state,
            lam,
            beam,
            energy=energy,
            diagnostics=(float(strain_term[0]), float(rotation_term[0]), float(strain)),
            stable=bool(strain_term[0] + rotation_term[0] <= 1.0 + _AT_STRENGTH),
        )

    def _record(
        self,
        kind: str,
        state: State,
        lam: float,
        beam: int = -1,
        *,
        energy=None,
        diagnostics=(np.nan, np.nan, np.nan),
        stable: bool = True,
    ) -> None:
        u = state.u(lam)
        if energy is None:
            energy = self.network.stored_energy(state.forces(lam))
        system = self._system
        strain_term, rotation_term, beam_strain = diagnostics
        event = Event(
            stage=self._stage.name,
            kind=kind,
            load=lam,
            displacement=system.displacement(u),
            force=system.force(state, lam),
            reaction=system.reaction_force(state, lam),
            n_broken=len(self.broken_order),
            beam=beam,
            strain_term=strain_term,
            rotation_term=rotation_term,
            beam_strain=beam_strain,
            work_external=self.work_external,
            work_eigenstrain=self.work_eigen,
            stored_energy=energy,
            released_energy=self.released,
            released_softening=self.softening_released,
            released_removal=self.released - self.softening_released - self.contact_released,
            released_contact=self.contact_released,
            friction_dissipation=self.friction,
            creep_dissipation=self.creep,
            stable=stable,
        )
        self.events.append(event)
        if stable and event.force > self._peak.force:
            self._peak = Peak(event.force, lam)
            law_state = self._failure.state()
            self._peak_state = (u.copy(), self.intact.copy(), self._facet_status(), law_state)
        if self.observer is not None:
            self.observer(event, u, self.intact)

    def _stage_end(self, u: np.ndarray, eta: float) -> StageEnd:
        """The state at the end of a stage, with the failure index and the facet gaps."""
        forces = self.network.forces(u, eta)
        gap = np.full(2 * self.lattice.n_beams, np.nan)
        c = self.contacts
        facet = c.beam >= 0
        gap[c.ids[facet]] = forces.gap[facet]
        return self._state_at(u, self.intact, self._facet_status(), eta, gap=gap)

    def _facet_status(self) -> np.ndarray:
        """(2 m,) status of every facet point (-1 where no contact point exists)."""
        status = np.full(2 * self.lattice.n_beams, -1, dtype=np.int8)
        c = self.contacts
        facet = c.beam >= 0
        status[c.ids[facet]] = c.status[facet]
        return status

    def _state_at(self, u, intact, status, eta: float, *, gap=None, law_state=None) -> StageEnd:
        """A state of the run with the failure index of its intact beams (with the
        failure law's per-beam `law_state` then, default now)."""
        network = self.network
        reference = eta * network.beam_eigen
        if network.beam_offset is not None:
            reference = reference + network.beam_offset
        deformation = network.beam_operator @ u - reference
        index = self._failure.failure_index(deformation, law_state)
        index[~intact] = 0.0
        gap = np.full(2 * self.lattice.n_beams, np.nan) if gap is None else gap
        return StageEnd(u.copy(), intact.copy(), index, gap, status)

    def _result(self) -> FractureResult:
        if self._system is not None:
            self._solves += self._system.n_solves
            self._factorizations += self._system.n_factorizations
            self._system = None
        c = self.contacts
        contact_status = np.full(2 * self.lattice.n_beams, -1, dtype=np.int8)
        facet = c.beam >= 0
        contact_status[c.ids[facet]] = c.status[facet]
        return FractureResult(
            **event_columns(self.events),
            broken_order=np.array(self.broken_order, dtype=int),
            broken_stage=np.array(self.broken_stage, dtype=str),
            intact=self.intact.copy(),
            displacement_field=self.u.copy(),
            contact_status=contact_status,
            stop_reason=self.stop_reason,
            stop_detail=self.stop_detail,
            stage_ends=self._stage_fields,
            peak_states=self._peak_states,
            n_solves=self._solves,
            n_factorizations=self._factorizations,
            contact_holds=self.contact_holds,
            released_cells=np.array(self.free_parts.cells, dtype=int),
            released_fragments=self.free_parts.fragments,
            held_bodies=self.free_parts.held_names,
            contact_released_energy=self.contact_released,
            softening_released_energy=self.softening_released,
            beam_dissipated_energy=self.beam_dissipated,
            beam_dissipated_each=self.beam_dissipated_each.copy(),
        )
