"""Loading stages of a fracture run, the events it records and the result it produces."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beamparticle.io import write_csv
from beamparticle.io.vtu import write_lattice_vtu
from beamparticle.lattice.assembly import beam_response
from beamparticle.lattice.contact import ContactBatch
from beamparticle.stopping import StopReason

__all__ = [
    "Stage",
    "Event",
    "StageEnd",
    "FractureResult",
    "EVENT_KINDS",
    "write_snapshot",
]

#: kinds of recorded events
EVENT_KINDS = ("start", "break", "settled", "contact", "end", "stop", "soften")


@dataclass(frozen=True)
class Stage:
    """One loading stage of a fracture run (see :mod:`beamparticle.lattice.fracture`).

    Attributes
    ----------
    name : str
        Label of the stage in the results.
    prescribed : ndarray
        DOFs held during the stage; they start at their current values.
    prescribed_rate : ndarray or float
        Their rate per unit load parameter (m or rad per unit ``lam``).
    eigen_rate : float
        Rate of the eigenstrain multiplier (1 over a shrinkage stage of end 1).
    eigenstrain : ndarray, optional
        (m,) the beams' eigenstrain per unit multiplier from this stage on (a history
        that is not proportional in space, such as a drying whose profile changes): at
        the start of the stage the eigenstrain reached is kept as a fixed part and the
        multiplier restarts at 0, so the stage adds ``lam * eigen_rate * eigenstrain``
        to it (:meth:`~beamparticle.lattice.springs.SpringNetwork.rebase_eigenstrain`).
        Default: the pattern of the stages before goes on.
    body_rate : float
        Rate of the multiplier of the body force (the weight of the cells, given to the
        solver): 1 over a stage of end 1 that lays the specimen on its supports.
    end : float
        Load parameter at the end of the stage (0: a stage at rest, which only lets the
        specimen re-equilibrate after a cut).
    force_pattern : ndarray, optional
        (N,) applied force pattern (N per unit P), for indirect control.
    control : ndarray, optional
        (N,) vector ``a``: indirect control keeps ``a . u`` = start value + ``lam``.
    displacement_measure, force_measure : ndarray, optional
        (N,) vectors giving the recorded displacement ``d . u`` and force ``w . R`` (R
        the reactions at the prescribed DOFs); with indirect control the force is P.
    reaction_measure : ndarray, optional
        (N,) weights of a second recorded force ``w . R`` (the support reactions of a
        bending test, which must balance the load).
    contacts : ContactBatch, optional
        Contact points created at the start of the stage, closed and at zero force (the
        plates of a test brought into contact with the deformed specimen).
    remove_beams : ndarray, optional
        Beams removed at the start of the stage without a contact interface (material cut
        away, such as a notch sawn after drying); the stored energy they held is counted
        as released.
    remove_cells : ndarray, optional
        Cells cut away at the start of the stage: the contact points touching them are
        deleted. Their DOFs must be in `prescribed`.
    relax : float, optional
        At the start of the stage every spring force is multiplied by this factor at
        fixed displacements (creep relaxation of the stresses of the stage before).
    threshold_factor : float
        The failure thresholds are multiplied by this factor during the stage (creep:
        ``1 + phi``, the stresses being those of the elastic solution over ``1 + phi``).
    stop_force_fraction : float, optional
        Past the peak, stop once the force has fallen below this fraction of its peak,
        unless it grows again at more than this fraction of the stage's initial
        stiffness (as when a loading plate catches up with a specimen that sagged away
        from it after an avalanche of breaks).
    post_peak_factor : float
        "Past the peak" means a load parameter at least this many times the one at the
        largest force so far (an avalanche that unloads the specimen right after an
        early peak does not end the test while it can still carry load).
    load_body : int, optional
        The extra body (plate) that loads the specimen: while none of its contact
        points is closed (the specimen has sagged away from it after an avalanche) the
        force is zero for want of contact, and the force-fraction stop waits.
    max_displacement : float, optional
        Stop when the displacement measure reaches this value.
    end_reason : StopReason
        The reason reported when the run ends at the end of this stage.
    """

    name: str
    prescribed: np.ndarray
    prescribed_rate: np.ndarray | float = 0.0
    eigen_rate: float = 0.0
    eigenstrain: np.ndarray | None = None
    body_rate: float = 0.0
    end: float = 1.0
    force_pattern: np.ndarray | None = None
    control: np.ndarray | None = None
    displacement_measure: np.ndarray | None = None
    force_measure: np.ndarray | None = None
    reaction_measure: np.ndarray | None = None
    contacts: ContactBatch | None = None
    remove_beams: np.ndarray | None = None
    remove_cells: np.ndarray | None = None
    relax: float | None = None
    threshold_factor: float = 1.0
    stop_force_fraction: float | None = None
    post_peak_factor: float = 1.5
    load_body: int | None = None
    max_displacement: float | None = None
    end_reason: StopReason = StopReason.COMPLETED


@dataclass(frozen=True)
class StageEnd:
    """The state at the end of a stage: displacements ``u`` (N,), the ``intact`` beams
    (m,), the ``failure_index`` ``P`` of every beam (m,; 0 for broken ones), and for
    every facet point (2 m,) its contact gap (m; NaN where no contact point exists) and
    status (-1 where none, else OPEN, STICK, SLIP)."""

    u: np.ndarray
    intact: np.ndarray
    failure_index: np.ndarray
    facet_gap: np.ndarray
    facet_status: np.ndarray


def _column(name: str):
    """A field of :class:`Event` written as the column `name` of ``events.csv``."""
    return field(metadata={"column": name})


@dataclass(frozen=True, slots=True)
class Event:
    """One recorded point of a fracture run: the state at an event, with the energies.

    ``kind`` is one of :data:`EVENT_KINDS`; ``load`` the stage's load parameter;
    ``displacement`` (m) and ``force`` (N) the stage's measures, ``reaction`` (N) its
    reaction measure (the support reactions of a bending test); ``n_broken`` the beams
    broken so far; ``beam`` the beam breaking (else -1), with the two terms of its
    failure index (``strain_term`` ``(<eps>+/eps_cr)^p``, ``rotation_term``
    ``(|dtheta|/theta_cr)^q``) and its mechanical axial strain ``beam_strain``
    (positive in tension; NaN for other events); the energies (J) are totals since the
    start of the run. The released energy is split by the mechanism that gave it up:
    ``released_softening`` at the teeth of softening beams (saw-tooth law),
    ``released_contact`` at contact switches outside cascades (a point that slips or
    opens and lets the state run to another equilibrium), and ``released_removal`` the
    rest, at the removal of beams (every break of a brittle lattice); the three add up
    to ``released_energy`` (to round-off). ``stable`` is False for a break whose beam
    is above its strength (``P > 1``: inside an avalanche, or at the start of a stage):
    the test passes through that state at a fixed load but could not hold it. The first
    break of an avalanche reached by loading (its beam just at ``P = 1``) and the
    ``settled`` state where an avalanche ends are stable, as are all other events; the
    curve of a test and its peak are those of the stable events.
    """

    stage: str = _column("stage")
    kind: str = _column("kind")
    load: float = _column("load_parameter")
    displacement: float = _column("displacement_m")
    force: float = _column("force_N")
    reaction: float = _column("reaction_N")
    n_broken: int = _column("n_broken_beams")
    beam: int = _column("beam")
    strain_term: float = _column("strain_term")
    rotation_term: float = _column("rotation_term")
    beam_strain: float = _column("beam_strain")
    work_external: float = _column("work_external_J")
    work_eigenstrain: float = _column("work_eigenstrain_J")
    stored_energy: float = _column("stored_energy_J")
    released_energy: float = _column("released_energy_J")
    released_softening: float = _column("released_energy_softening_J")
    released_removal: float = _column("released_energy_removal_J")
    released_contact: float = _column("released_energy_contact_switches_J")
    friction_dissipation: float = _column("friction_dissipation_J")
    creep_dissipation: float = _column("creep_dissipation_J")
    stable: bool = _column("stable")


_EVENT_FIELDS = dataclasses.fields(Event)
_EVENT_TYPES = {"str": str, "int": int, "float": float, "bool": bool}


def event_columns(events: list[Event]) -> dict[str, np.ndarray]:
    """Return one array per field of :class:`Event` over `events` (named as the fields)."""
    return {
        f.name: np.array([getattr(e, f.name) for e in events], dtype=_EVENT_TYPES[f.type])
        for f in _EVENT_FIELDS
    }


@dataclass
class FractureResult:
    """Everything a fracture run produced; event arrays have one entry per recorded event.

    Event arrays: one per field of :class:`Event` (``stage``, ``kind``, ``load``,
    ``displacement``, ``force``, ``reaction``, ``n_broken``, ``beam`` and its
    ``strain_term``, ``rotation_term``, ``beam_strain``, the energies in J (the
    released energy also by mechanism), and ``stable``). Final
    state: ``intact`` (m,), ``displacement_field`` (N,), ``contact_status`` (2 m,: -1
    for no contact, else OPEN, STICK, SLIP, of each facet point), ``broken_order`` with
    the stage of each break, ``stop_reason`` (a
    :class:`~beamparticle.stopping.StopReason`) and ``stop_detail`` (what happened and
    where). ``contact_holds`` counts the contact iterations where a point flipping
    between stick and slip at one load was held in its state (non-associated friction
    can leave the rate problem without a consistent solution; the energy balance shows
    the effect). ``stage_ends`` and ``peak_states`` hold the state at the end of each
    stage and at its largest force. ``released_cells`` are the cells of loose fragments
    taken out of the mechanics (held in place, their contacts removed),
    ``released_fragments`` their number, ``held_bodies`` the extra bodies (plates) whose
    free motion was held.
    """

    stage: np.ndarray
    kind: np.ndarray
    load: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    reaction: np.ndarray
    n_broken: np.ndarray
    beam: np.ndarray
    strain_term: np.ndarray
    rotation_term: np.ndarray
    beam_strain: np.ndarray
    work_external: np.ndarray
    work_eigenstrain: np.ndarray
    stored_energy: np.ndarray
    released_energy: np.ndarray
    released_softening: np.ndarray
    released_removal: np.ndarray
    released_contact: np.ndarray
    friction_dissipation: np.ndarray
    creep_dissipation: np.ndarray
    stable: np.ndarray
    broken_order: np.ndarray
    broken_stage: np.ndarray
    intact: np.ndarray
    displacement_field: np.ndarray
    contact_status: np.ndarray
    stop_reason: StopReason
    stop_detail: str = ""
    stage_ends: dict[str, StageEnd] = field(default_factory=dict)
    peak_states: dict[str, StageEnd] = field(default_factory=dict)
    n_solves: int = 0
    n_factorizations: int = 0
    contact_holds: int = 0
    released_cells: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    released_fragments: int = 0
    held_bodies: tuple[str, ...] = ()
    #: the part of the released energy (J) given up at contact switches outside cascades
    contact_released_energy: float = 0.0
    #: the part of the released energy (J) given up at the teeth of softening beams
    softening_released_energy: float = 0.0
    #: the energy (J) softening and breaking beams gave up themselves, their elastic
    #: energy at a break, its part a tooth takes (:meth:`BeamEvent.dissipated
    #: <beamparticle.lattice.laws.BeamEvent.dissipated>`); the rest of the released
    #: energy is redistribution at fixed loads
    beam_dissipated_energy: float = 0.0
    #: (m,) the part of it each beam gave up (J)
    beam_dissipated_each: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def energy_balance_error(self) -> float:
        """Return ``max |W - (E + R + D)| / max |W|`` over the events (W all input work,
        D the friction and creep dissipation)."""
        work = self.work_external + self.work_eigenstrain
        balance = work - (
            self.stored_energy
            + self.released_energy
            + self.friction_dissipation
            + self.creep_dissipation
        )
        scale = max(np.abs(work).max(initial=0.0), np.abs(self.stored_energy).max(initial=0.0))
        return float(np.abs(balance).max(initial=0.0) / scale) if scale > 0 else 0.0

    def of_stage(self, name: str) -> np.ndarray:
        """Return a boolean mask of the events of stage `name`."""
        return self.stage == name

    @property
    def dominant_term(self) -> np.ndarray:
        """Per event: ``strain`` or ``rotation``, the larger term of a break's failure
        index; empty for other events."""
        breaks = self.kind == "break"
        return np.where(
            breaks, np.where(self.strain_term >= self.rotation_term, "strain", "rotation"), ""
        )

    @property
    def axial_state(self) -> np.ndarray:
        """Per event: ``tension`` or ``compression`` along the axis of a breaking beam."""
        breaks = self.kind == "break"
        return np.where(breaks, np.where(self.beam_strain > 0, "tension", "compression"), "")

    def break_diagnostics(self, stage: str) -> dict:
        """Count the breaks of `stage` by dominant term and by axial state."""
        rows = self.of_stage(stage) & (self.kind == "break")
        term, axial = self.dominant_term[rows], self.axial_state[rows]
        return {
            f"breaks_{stage}_strain_dominated": int(np.count_nonzero(term == "strain")),
            f"breaks_{stage}_rotation_dominated": int(np.count_nonzero(term == "rotation")),
            f"breaks_{stage}_in_tension": int(np.count_nonzero(axial == "tension")),
            f"breaks_{stage}_in_compression": int(np.count_nonzero(axial == "compression")),
        }

    def save(
        self,
        directory: str | Path,
        lattice=None,
        *,
        curve_stage: str | None = None,
        beam_eigenstrain=0.0,
    ) -> None:
        """Write the tables of the run, and with `lattice` its VTU snapshots.

        ``events.csv`` (every event); for `curve_stage`, the curve of that stage through
        its stable events as ``force_displacement.csv`` (``displacement_m``,
        ``force_N``); with `lattice`, ``final.vtu``, ``after_<stage>.vtu`` at the end
        of every other stage and ``peak.vtu`` at the largest force of `curve_stage`.
        """
        directory = Path(directory)
        columns = {f.metadata["column"]: getattr(self, f.name) for f in _EVENT_FIELDS}
        columns.update({"dominant_term": self.dominant_term, "axial_state": self.axial_state})
        write_csv(directory / "events.csv", columns)
        if curve_stage is not None:
            rows = self.of_stage(curve_stage) & self.stable
            write_csv(
                directory / "force_displacement.csv",
                {"displacement_m": self.displacement[rows], "force_N": self.force[rows]},
            )
        if lattice is None:
            return
        fields = {"final": (self.displacement_field, self.intact)}
        if curve_stage in self.peak_states:
            peak = self.peak_states[curve_stage]
            fields["peak"] = (peak.u, peak.intact)
        for name, end in self.stage_ends.items():
            if name != curve_stage:
                fields[f"after_{name}"] = (end.u, end.intact)
        for name, (u, intact) in fields.items():
            write_snapshot(directory / f"{name}.vtu", lattice, u, intact, beam_eigenstrain)


def write_snapshot(path, lattice, u: np.ndarray, intact: np.ndarray, beam_eigenstrain=0.0) -> None:
    """Write a VTU snapshot with the cells' motion and the beams' state."""
    cell_u = u[: lattice.n_dofs]
    response = beam_response(lattice, cell_u, beam_eigenstrain=beam_eigenstrain, intact=intact)
    write_lattice_vtu(
        path,
        lattice,
        cell_u,
        beam_data={
            "broken": (~intact).astype(float),
            "axial_force_N": response.axial_force,
            "mechanical_strain": response.mechanical_strain,
            "rotation_rad": response.rotation,
        },
    )
