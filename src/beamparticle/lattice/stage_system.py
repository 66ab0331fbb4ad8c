"""The linear system of one loading stage, solved and updated as the lattice cracks.

Within a stage the load is a parameter ``lam``: prescribed DOFs at
``start + lam * rate``, eigenstrain multiplier ``eta_start + lam * eta_rate``, or
(indirect control) a force pattern of unknown magnitude ``P`` keeping
``control . u = c_start + lam``. For a fixed state (intact beams, contact states)
equilibrium on the free DOFs is linear, so the solution is affine in ``lam``
(:class:`State`).

Three unnormalised solutions are kept: for the base load, the load rate and the unit
force pattern. When springs switch on or off the old solutions, in equilibrium for the
old state, leave a residual for the new one equal to the (local) force change of those
springs; it is accumulated, and one solve of it updates the solutions:
``u' = u - K'^-1 r``. During a cascade of breaks at fixed load only the combination at
that load is solved (:meth:`StageSystem.solve_at`, one right-hand side);
:meth:`StageSystem.complete` then solves the rate. A change at a complete state
that needs the rates next (a contact switch) solves every column at once
(:meth:`StageSystem.solve_complete`). A solve from scratch every
`resync_every` updates keeps round-off from accumulating.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from beamparticle.lattice.active_set import ContactValues
from beamparticle.lattice.backends import Backend, SingularMatrixError
from beamparticle.lattice.contact import OPEN, SLIP, STICK
from beamparticle.lattice.equilibrium import EquilibriumSystem
from beamparticle.lattice.mechanisms import NoLoadPathError
from beamparticle.lattice.model import extra_dofs
from beamparticle.lattice.springs import SpringForces, SpringNetwork
from beamparticle.lattice.stages import Stage

__all__ = ["State", "StageSystem"]


@dataclass(frozen=True, slots=True)
class State:
    """Solution of one state: every quantity is ``a + lam * b``.

    A *complete* state knows the dependence on the load; a state solved at the current
    load only (``complete=False``) holds the values there, with zero rates. ``u`` the
    displacements (m, rad), ``load`` the magnitude of the force pattern (N, indirect
    control), ``forces`` the spring forces, ``reaction`` the internal forces at the
    prescribed DOFs.
    """

    u_a: np.ndarray
    u_b: np.ndarray
    load_a: float
    load_b: float
    forces_a: SpringForces
    forces_b: SpringForces
    reaction_a: np.ndarray
    reaction_b: np.ndarray
    complete: bool = True

    def u(self, lam: float) -> np.ndarray:
        return self.u_a + lam * self.u_b if self.complete else self.u_a

    def forces(self, lam: float) -> SpringForces:
        return self.forces_a.plus(self.forces_b, lam) if self.complete else self.forces_a

    def contact_values(self) -> ContactValues:
        """The affine normal force N (>= 0 in compression), tangential force, gap, slide."""
        fa, fb = self.forces_a, self.forces_b
        return ContactValues(
            normal=(-fa.normal, -fb.normal),
            tangential=(fa.tangential, fb.tangential),
            gap=(fa.gap, fb.gap),
            slide=(fa.slide, fb.slide),
        )


class StageSystem:
    """Equilibrium of `network` under `stage`, starting from displacements `u`, `eta`.

    `held_dofs` (loose pieces held earlier) stay at their current values.
    """

    def __init__(
        self,
        network: SpringNetwork,
        stage: Stage,
        u: np.ndarray,
        eta: float,
        *,
        backend: Backend,
        held_dofs=(),
        body_force=None,
        body_start: float = 0.0,
        refactor_after: int = 6000,
        resync_every: int = 50,
    ):
        self.network = network
        self.stage = stage
        self.backend = backend
        self.refactor_after = refactor_after
        self.resync_every = resync_every
        self.n_dofs = network.n_dofs
        self.solves_before = 0
        self.factorizations_before = 0
        prescribed = np.asarray(stage.prescribed, dtype=np.int64)
        rate = np.broadcast_to(np.asarray(stage.prescribed_rate, dtype=float), prescribed.shape)
        held = np.setdiff1d(np.asarray(held_dofs, dtype=np.int64), prescribed)
        dofs = np.r_[prescribed, held]
        self.eta_start = eta
        self.eta_rate = stage.eigen_rate
        # a body force (the weight of the cells) times a multiplier body_start + lam rate
        self.body = np.zeros(self.n_dofs) if body_force is None else np.asarray(body_force)
        self.body_start = body_start
        self.body_rate = stage.body_rate
        self.control_start = float(stage.control @ u) if stage.control is not None else 0.0
        self.pattern = (
            np.zeros(self.n_dofs)
            if stage.force_pattern is None
            else np.asarray(stage.force_pattern, dtype=float)
        )
        # values far below the displacements and forces of the stage are round-off
        reach = max(
            np.abs(u).max(initial=0.0),
            np.abs(rate).max(initial=0.0) * abs(stage.end),
            abs(stage.end) if stage.control is not None else 0.0,
            np.abs(network.beam_eigen).max(initial=0.0) * abs(self.eta_rate * stage.end),
        )
        lattice = network.lattice
        self.gap_floor = max(1e-10 * reach, 1e-16 * float(np.median(lattice.beam_length)))
        self.force_floor = self.gap_floor * float(np.median(network.facet_points.normal_stiffness))
        self._system = None
        self._set_prescribed(dofs, u[dofs], np.r_[rate, np.zeros(len(held))])

    # ------------------------------------------------------------------ DOFs and factor
    @property
    def n_solves(self) -> int:
        return self.solves_before + self._system.n_solves

    @property
    def n_factorizations(self) -> int:
        return self.factorizations_before + self._system.n_factorizations

    def _set_prescribed(self, dofs, start, rate) -> None:
        self.prescribed = np.asarray(dofs, dtype=np.int64)
        self._prescribed_position = np.full(self.n_dofs, -1)
        self._prescribed_position[self.prescribed] = np.arange(len(self.prescribed))
        free = np.ones(self.n_dofs, dtype=bool)
        free[self.prescribed] = False
        self.free = np.flatnonzero(free)
        self._free_index = np.full(self.n_dofs, -1)
        self._free_index[self.free] = np.arange(len(self.free))
        self.prescribed_start = np.asarray(start, dtype=float).copy()
        self.prescribed_rate = np.asarray(rate, dtype=float).copy()
        p = self.prescribed
        self._reaction_rows = self.network.beam_operator_t[p]
        if self._system is not None:
            self.solves_before += self._system.n_solves
            self.factorizations_before += self._system.n_factorizations

        def assemble():
            return self.network.assemble()[self.free][:, self.free]

        self._system = EquilibriumSystem(
            assemble(), self.backend, assemble=assemble, refactor_after=self.refactor_after
        )
        self._update_slip_terms()

    def hold(self, dofs: np.ndarray, values: np.ndarray) -> None:
        """Hold more DOFs at `values` for the rest of the stage (refactorises)."""
        self._set_prescribed(
            np.r_[self.prescribed, dofs],
            np.r_[self.prescribed_start, values],
            np.r_[self.prescribed_rate, np.zeros(len(dofs))],
        )

    def _free_columns(self, rows, scale) -> sp.csc_matrix:
        """Columns ``scale_k rows_k^T`` restricted to the free DOFs (`rows`: a few operator
        rows, sparse or as :class:`_Rows`)."""
        rows = _rows_of(rows)
        target = self._free_index[rows.col]
        keep = target >= 0
        return sp.csc_matrix(
            (rows.data[keep] * np.asarray(scale)[rows.row[keep]], (target[keep], rows.row[keep])),
            shape=(len(self.free), rows.count),
        )

    def _update_slip_terms(self) -> None:
        c = self.network.contacts
        slip = np.flatnonzero(c.status == SLIP)
        # frictionless sliding carries no Coulomb force: no coupling
        slip = slip[c.friction[slip] > 0]
        u_cols = self._free_columns(
            c.tangential_rows[slip],
            -c.slip_sign[slip] * c.friction[slip] * c.normal_stiffness[slip],
        )
        v_cols = self._free_columns(c.normal_rows[slip], np.ones(len(slip)))
        # a slipping point's u column is set by its id and slip direction
        keys = list(zip(c.ids[slip].tolist(), c.slip_sign[slip].tolist(), strict=True))
        self._system.set_slip(keys, u_cols, v_cols)

    # ------------------------------------------------------------------ solutions
    def _column_loads(self):
        """(eta, offsets) of the three raw solutions: base, rate, unit force pattern."""
        return ((self.eta_start, True), (self.eta_rate, False), (0.0, False))

    def solve_full(self) -> State:
        """Return the complete solution of the current state, solved from scratch."""
        N, p, free = self.n_dofs, self.prescribed, self.free
        raw = np.zeros((N, 3), order="F")  # columns contiguous: each is a displacement
        raw[p, 0] = self.prescribed_start
        raw[p, 1] = self.prescribed_rate
        rhs = np.zeros((len(free), 3))
        for k, (eta, offsets) in enumerate(self._column_loads()):
            forces = self.network.forces(raw[:, k], eta, offsets=offsets)
            rhs[:, k] = -self.network.internal_force(forces)[free]
        rhs[:, 2] += self.pattern[free]
        rhs[:, 0] += self.body_start * self.body[free]
        rhs[:, 1] += self.body_rate * self.body[free]
        columns = [0, 1, 2] if self.stage.control is not None else [0, 1]
        raw[np.ix_(free, columns)] = self._system.solve(rhs[:, columns])
        self._raw = raw
        self._pending = np.zeros((N, 3), order="F")
        self._updates = 0
        self._partial = None
        return self._finish(raw)

    def solve_at(self, lam: float) -> State:
        """Return the state after the recorded changes, solved at load `lam` only."""
        self._updates += 1
        free, control = self.free, self.stage.control
        columns = [(self._pending[:, 0] + lam * self._pending[:, 1])[free]]
        if control is not None:
            columns.append(self._pending[free, 2])
        solution = self._system.solve(np.column_stack(columns))
        at_load = self._raw[:, 0] + lam * self._raw[:, 1]
        at_load[free] -= solution[:, 0]
        load, pattern_response, u = 0.0, None, at_load
        if control is not None:
            pattern_response = self._raw[:, 2].copy()
            pattern_response[free] -= solution[:, 1]
            load = (self.control_start + lam - float(control @ at_load)) / self._response(
                pattern_response
            )
            u = at_load + load * pattern_response
        if not np.all(np.isfinite(u)):
            raise SingularMatrixError("solution is not finite (a free mechanism)")
        self._partial = (lam, at_load, pattern_response)
        forces = self.network.forces(u, self.eta_start + lam * self.eta_rate)
        body = (self.body_start + lam * self.body_rate) * self.body[self.prescribed]
        reaction = self.reaction(forces) - load * self.pattern[self.prescribed] - body
        return State(
            u_a=u,
            u_b=np.broadcast_to(0.0, u.shape),
            load_a=load,
            load_b=0.0,
            forces_a=forces,
            forces_b=forces.zeros(),
            reaction_a=reaction,
            reaction_b=np.broadcast_to(0.0, reaction.shape),
            complete=False,
        )

    def complete(self, lam: float) -> State:
        """Return the complete state at `lam` after :meth:`solve_at`: solves the rate."""
        if self._updates > self.resync_every:
            return self.solve_full()
        partial_lam, at_load, pattern_response = self._partial
        if partial_lam != lam:
            raise RuntimeError("completing a state solved at another load")
        free = self.free
        raw = self._raw  # updated in place: the states hold copies of its columns
        raw[free, 1] -= self._system.solve(self._pending[free, 1])
        raw[:, 0] = at_load - lam * raw[:, 1]
        if pattern_response is not None:
            raw[:, 2] = pattern_response
        self._pending.fill(0.0)
        self._partial = None
        return self._finish(raw)

    def solve_complete(self) -> State:
        """Return the complete state after the recorded changes: all columns in one solve.

        Cheaper than :meth:`solve_at` followed by :meth:`complete` when the rates are
        needed next (a contact change decided at a complete state).
        """
        self._updates += 1
        if self._updates > self.resync_every:
            return self.solve_full()
        width = 3 if self.stage.control is not None else 2
        free, raw = self.free, self._raw  # updated in place: states hold copies
        rhs = np.empty((len(free), width), order="F")
        for column in range(width):
            rhs[:, column] = self._pending[free, column]
        solution = self._system.solve(rhs)
        for column in range(width):
            raw[free, column] -= solution[:, column]
        self._pending.fill(0.0)
        self._partial = None
        return self._finish(raw)

    def _response(self, pattern_response: np.ndarray) -> float:
        response = float(self.stage.control @ pattern_response)
        if not abs(response) > 0:
            raise NoLoadPathError(
                f"the controlled opening no longer responds to the load: {self._why_no_response()}"
            )
        return response

    def _why_no_response(self) -> str:
        """What cut the controlled opening off from the load, said plainly."""
        body = self.stage.load_body
        if body is None:
            return "nothing carries the load pattern to it"
        c = self.network.contacts
        if not np.any(c.status[c.touching(extra_dofs(self.network.lattice, [body]))] != OPEN):
            return (
                "the loading plate has let go of the specimen (an avalanche of breaks sprang "
                "the beam away from it), and the load cannot hold the opening any more"
            )
        return "the specimen under the loading plate broke away from the crack mouth"

    def _finish(self, raw: np.ndarray) -> State:
        u_a, u_b = raw[:, 0].copy(), raw[:, 1].copy()
        load_a = load_b = 0.0
        if self.stage.control is not None:
            u_f = raw[:, 2]
            response = self._response(u_f)
            load_a = (self.control_start - float(self.stage.control @ u_a)) / response
            load_b = 1.0 / response
            u_a += load_a * u_f
            u_b += load_b * u_f
        if not (np.all(np.isfinite(u_a)) and np.all(np.isfinite(u_b))):
            raise SingularMatrixError("solution is not finite (a free mechanism)")
        forces_a = self.network.forces(u_a, self.eta_start)
        forces_b = self.network.forces(u_b, self.eta_rate, offsets=False)
        p = self.prescribed
        return State(
            u_a=u_a,
            u_b=u_b,
            load_a=load_a,
            load_b=load_b,
            forces_a=forces_a,
            forces_b=forces_b,
            reaction_a=self.reaction(forces_a)
            - load_a * self.pattern[p]
            - self.body_start * self.body[p],
            reaction_b=self.reaction(forces_b)
            - load_b * self.pattern[p]
            - self.body_rate * self.body[p],
        )

    def reaction(self, forces: SpringForces) -> np.ndarray:
        """Internal forces at the prescribed DOFs (the reactions, before applied loads)."""
        c = self.network.contacts
        reaction = (
            self._reaction_rows @ forces.beam
            + self._at_prescribed(c.normal_rows, forces.normal)
            + self._at_prescribed(c.tangential_rows, forces.tangential)
        )
        if forces.ground is not None:  # a foundation's springs at held DOFs
            position = self._prescribed_position[self.network.foundation.dofs]
            hit = position >= 0
            reaction[position[hit]] += forces.ground[hit]
        return reaction

    def _at_prescribed(self, rows: sp.csr_matrix, values: np.ndarray) -> np.ndarray:
        """``(rows^T values)`` at the prescribed DOFs, from the few entries there."""
        out = np.zeros(len(self.prescribed))
        position = self._prescribed_position[rows.indices]
        hit = np.flatnonzero(position >= 0)
        if hit.size:
            row = np.searchsorted(rows.indptr, hit, side="right") - 1
            np.add.at(out, position[hit], rows.data[hit] * values[row])
        return out

    # ------------------------------------------------------------------ measures
    def force(self, state: State, lam: float) -> float:
        """The recorded force: the load P (indirect control) or ``w . R``."""
        if self.stage.control is not None:
            return state.load_a + lam * state.load_b
        if self.stage.force_measure is None:
            return 0.0
        weights = np.asarray(self.stage.force_measure)[self.prescribed]
        return float(weights @ (state.reaction_a + lam * state.reaction_b))

    def force_rate(self, state: State) -> float:
        """The rate of the recorded force per unit load parameter (N per unit lam)."""
        if self.stage.control is not None:
            return float(state.load_b)
        if self.stage.force_measure is None:
            return 0.0
        weights = np.asarray(self.stage.force_measure)[self.prescribed]
        return float(weights @ state.reaction_b)

    def reaction_force(self, state: State, lam: float) -> float:
        """The recorded reaction ``w . R`` of the stage's reaction measure (0 if none)."""
        if self.stage.reaction_measure is None:
            return 0.0
        weights = np.asarray(self.stage.reaction_measure)[self.prescribed]
        return float(weights @ (state.reaction_a + lam * state.reaction_b))

    def displacement(self, u: np.ndarray) -> float:
        """The recorded displacement ``d . u``."""
        measure = self.stage.displacement_measure
        return 0.0 if measure is None else float(np.asarray(measure) @ u)

    # ------------------------------------------------------------------ changes
    def _rows_at_raw(self, rows) -> np.ndarray:
        """``rows @ raw`` (k, 3) from the rows' entries."""
        rows = _rows_of(rows)
        values = np.zeros((rows.count, self._raw.shape[1]))
        np.add.at(values, rows.row, rows.data[:, None] * self._raw[rows.col])
        return values

    def _add_residual(self, rows, response, sign: float) -> None:
        """Record ``sign rows^T f`` with ``f = response(rows @ raw)``, (k, 3)."""
        rows = _rows_of(rows)
        self._scatter(rows, sign * response(self._rows_at_raw(rows)))

    def _scatter(self, rows, forces: np.ndarray) -> None:
        """Add ``rows^T forces`` to the pending residual, touching only the rows' DOFs."""
        rows = _rows_of(rows)
        np.add.at(self._pending, rows.col, rows.data[:, None] * forces[rows.row])

    def remove_beam(self, beam: int) -> None:
        """Break `beam`: a rank-3 downdate; its facet becomes an open contact."""
        network = self.network
        rows, stiffness = self._take_beam_stiffness(beam, 1.0)
        # a beam of a triangle of intact beams is no bridge: the stiffness stays definite
        definite = network.in_intact_triangle(beam)
        network.remove_beams([beam], contact=True)
        self._system.modify(self._free_columns(rows, np.sqrt(stiffness)), -1.0, definite=definite)

    def soften_beam(self, beam: int, ratio) -> None:
        """Multiply the stiffness of `beam` by `ratio` in (0, 1), one for its three modes
        or one per mode (3,): a rank-3 downdate by ``(1 - ratio)`` of its stiffness; the
        stiffness stays definite (the beam holds)."""
        per_mode = np.ndim(ratio) > 0
        fraction = 1.0 - (np.asarray(ratio, dtype=float) if per_mode else ratio)
        rows, taken = self._take_beam_stiffness(beam, fraction)
        self.network.soften_beams([beam], np.reshape(ratio, (1, 3)) if per_mode else ratio)
        self._system.modify(self._free_columns(rows, np.sqrt(taken)), -1.0, definite=True)

    def _take_beam_stiffness(self, beam: int, fraction: float):
        """Record in the residual that `fraction` of the stiffness of `beam` goes; return
        its rows of the mode operator and the mode stiffnesses taken away."""
        network = self.network
        modes = slice(3 * beam, 3 * beam + 3)
        rows = _row_range(network.beam_operator, 3 * beam, 3)
        stiffness = fraction * network.active_stiffness[modes]
        etas = np.array([eta for eta, _ in self._column_loads()])
        reference = network.beam_eigen[modes, None] * etas
        if network.beam_offset is not None:
            reference = reference + network.beam_offset[modes, None] * _OFFSETS
        self._add_residual(rows, lambda q: stiffness[:, None] * (q - reference), -1.0)
        return rows, stiffness

    def restore_contacts(
        self, points: np.ndarray, status: np.ndarray, sign: np.ndarray, plastic_slip: np.ndarray
    ) -> State:
        """Put contact points back in earlier states, factorise afresh and solve.

        After a switch of several points that left the stiffness singular (the factor then
        holds a singular matrix, which no update can be trusted to undo); returns the
        complete solution of the restored state.
        """
        c = self.network.contacts
        c.status[points] = status
        c.slip_sign[points] = sign
        c.plastic_slip[points] = plastic_slip
        self._system.refactorize()
        self._update_slip_terms()
        return self.solve_full()

    def move_ground_reference(self, positions: np.ndarray, reference: np.ndarray) -> None:
        """Move the rest positions of foundation springs `positions` (indices into the
        foundation's DOFs) to `reference`; the stiffness is unchanged, the residual
        records the change of their forces (solve next)."""
        foundation = self.network.foundation
        change = reference - foundation.reference[positions]
        # the spring force k (u - reference) at the old solution changes by -k change
        np.add.at(
            self._pending[:, 0],
            foundation.dofs[positions],
            -foundation.stiffness[positions] * change,
        )
        foundation.reference[positions] = reference

    def switch_contacts(
        self, points: np.ndarray, new: np.ndarray, sign=None, new_plastic_slip=None
    ) -> None:
        """Switch existing contact points to new states, updating factor and residual."""
        c = self.network.contacts
        etas = np.array([eta for eta, _ in self._column_loads()])
        offsets = _OFFSETS
        old, old_sign = c.status[points].copy(), c.slip_sign[points].copy()
        old_slip = c.plastic_slip[points].copy()
        new_slip = old_slip if new_plastic_slip is None else new_plastic_slip
        was_closed, now_closed = old != OPEN, new != OPEN
        was_stick, now_stick = old == STICK, new == STICK
        was_slip, now_slip = old == SLIP, new == SLIP
        new_sign = old_sign if sign is None else np.where(now_slip, sign, old_sign)
        columns = {+1.0: [], -1.0: []}

        def spring(rows, k, response, sgn):
            rows = _rows_of(rows)
            if rows.count:
                self._add_residual(rows, response, sgn)
                columns[sgn].append(self._free_columns(rows, np.sqrt(k)))

        def normal(sel, sgn):
            idx = points[sel]
            k = c.normal_stiffness[idx]
            reference = c.eigen[idx, None] * etas + c.offset[idx, None] * offsets
            spring(c.normal_rows[idx], k, lambda q: k[:, None] * (q - reference), sgn)

        def tangential(sel, sgn, slips):
            idx = points[sel]
            k, g = c.tangential_stiffness[idx], slips[sel]
            spring(
                c.tangential_rows[idx], k, lambda q: k[:, None] * (q - g[:, None] * offsets), sgn
            )

        def coulomb(sel, sgn, signs):
            # the force s mu N on the tangential rows, N from the normal rows
            idx = points[sel]
            if idx.size:
                k, s, mu = c.normal_stiffness[idx], signs[sel], c.friction[idx]
                reference = c.eigen[idx, None] * etas + c.offset[idx, None] * offsets
                normal_values = self._rows_at_raw(c.normal_rows[idx])
                force = -(s * mu * k)[:, None] * (normal_values - reference)
                self._scatter(c.tangential_rows[idx], sgn * force)

        same_slip = new_slip == old_slip
        same_sign = new_sign == old_sign
        normal(was_closed & ~now_closed, -1.0)
        normal(now_closed & ~was_closed, +1.0)
        tangential(was_stick & ~(now_stick & same_slip), -1.0, old_slip)
        tangential(now_stick & ~(was_stick & same_slip), +1.0, new_slip)
        coulomb(was_slip & ~(now_slip & same_sign), -1.0, old_sign)
        coulomb(now_slip & ~(was_slip & same_sign), +1.0, new_sign)
        c.status[points] = new
        c.slip_sign[points] = new_sign
        c.plastic_slip[points] = new_slip
        if columns[+1.0]:
            self._system.modify(sp.hstack(columns[+1.0], format="csc"), +1.0)
        if columns[-1.0]:
            self._system.modify(sp.hstack(columns[-1.0], format="csc"), -1.0)
        if (was_slip | now_slip).any():
            self._update_slip_terms()


#: which of the three raw solutions (base, rate, unit force pattern) carry the references
_OFFSETS = np.array([1.0, 0.0, 0.0])


class _Rows(NamedTuple):
    """The entries of a few operator rows: local row, DOF and coefficient of each."""

    row: np.ndarray
    col: np.ndarray
    data: np.ndarray
    count: int


def _rows_of(rows) -> _Rows:
    """`rows` (a sparse matrix of a few rows, or already :class:`_Rows`) as entries."""
    if isinstance(rows, _Rows):
        return rows
    coo = sp.coo_matrix(rows)
    return _Rows(coo.row, coo.col, coo.data, rows.shape[0])


def _row_range(operator: sp.csr_matrix, start: int, count: int) -> _Rows:
    """Rows ``start .. start + count - 1`` of a CSR operator, read without slicing it."""
    bounds = operator.indptr[start : start + count + 1]
    return _Rows(
        np.repeat(np.arange(count), np.diff(bounds)),
        operator.indices[bounds[0] : bounds[-1]],
        operator.data[bounds[0] : bounds[-1]],
        count,
    )
