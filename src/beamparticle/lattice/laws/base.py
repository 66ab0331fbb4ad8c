"""The protocol of failure laws: what the event loop asks of a law, and what it gets back.

A law is given in two parts:

* a :class:`FailureLaw`, the law as a study's ``[failure]`` section states it (its name
  and parameters: immutable, hashable into a run's fingerprint), which builds
* a :class:`BeamFailure`, its state on one lattice: the thresholds of each beam's next
  event and whatever the law keeps per beam (a tooth). The solver holds it, asks it
  at every event and pickles it with its own state in a checkpoint.

An event is a change of one beam at a fixed load when its failure index reaches 1: the
beam keeps a fraction of its stiffness (the same for its three modes, or one per mode),
or none, when it is removed and its facet becomes a contact point (:class:`BeamEvent`).
The event loop (:mod:`beamparticle.lattice.fracture`) does the mechanics: it applies the
change to the factorisation, counts the energy and records the event; the law says when
an event comes and what it does.

Both protocols are :class:`typing.Protocol` classes, not abstract base classes: a law
is a plain dataclass, written and tested on its own, that needs no base class to be
plugged in (a test-only law in a test file, say), as the solver's other strategies
(:class:`~beamparticle.lattice.backends.Backend`, the progress reporters) are.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from beamparticle.lattice.failure import FailureCriterion

__all__ = ["BeamEvent", "BeamFailure", "FailureLaw", "REMOVAL"]


@dataclass(frozen=True, slots=True)
class BeamEvent:
    """What an event does to a beam: its stiffness after over before.

    ``stiffness_ratio`` is one number in [0, 1) for its three modes alike (0 removes the
    beam: its facet becomes a contact point), or three in (0, 1), one per mode
    (elongation, symmetric and antisymmetric rotation: the modes of
    :func:`~beamparticle.lattice.beam.mode_stiffness`), which keep the beam.
    """

    stiffness_ratio: float | tuple[float, float, float] = 0.0

    def __post_init__(self) -> None:
        ratio = np.asarray(self.stiffness_ratio, dtype=float)
        alike = ratio.ndim == 0 and 0.0 <= ratio < 1.0
        per_mode = ratio.shape == (3,) and bool(np.all((ratio > 0.0) & (ratio < 1.0)))
        if not (alike or per_mode):
            raise ValueError(
                "a stiffness ratio in [0, 1), or three in (0, 1) (one per mode), "
                f"got {self.stiffness_ratio!r}"
            )

    @property
    def removes(self) -> bool:
        """Whether the beam is removed (a break)."""
        return np.ndim(self.stiffness_ratio) == 0 and self.stiffness_ratio == 0.0

    @property
    def kind(self) -> str:
        """The event's kind in ``events.csv``: ``break`` (removed) or ``soften``."""
        return "break" if self.removes else "soften"

    def dissipated(self, mode_energy: np.ndarray) -> float:
        """The energy (J) the beam itself gives up, its `mode_energy` (3,: J, in each of
        its modes) before.

        At a fixed deformation the energy of a mode goes as its stiffness: the beam keeps
        ``stiffness_ratio`` of it (the energy the rest of the specimen releases into it
        at a fixed load is the solver's, counted as released, not here).

        >>> energy = np.array([1.0, 0.5, 0.5])
        >>> BeamEvent(0.25).dissipated(energy), BeamEvent().dissipated(energy)
        (1.5, 2.0)
        >>> BeamEvent((0.5, 0.8, 0.8)).dissipated(energy)
        0.7
        """
        if np.ndim(self.stiffness_ratio) == 0:
            return float(np.sum(mode_energy)) * (1.0 - self.stiffness_ratio)
        return float(np.sum(mode_energy * (1.0 - np.asarray(self.stiffness_ratio))))


#: the event of a beam removed at once
REMOVAL = BeamEvent(0.0)


class BeamFailure(Protocol):
    """The state of a failure law on one lattice, which the event loop drives.

    Attributes
    ----------
    criterion : FailureCriterion
        The thresholds of each beam's next event in the present stage (its scaling
        applied): the solver finds the next event, and the most critical beam, with it,
        and never changes it.
    """

    criterion: FailureCriterion

    def start_stage(self, threshold_factor: float) -> None:
        """Set :attr:`criterion` for a stage whose thresholds are scaled by
        `threshold_factor` (creep: ``1 + phi``)."""
        ...

    def next_event(self, beam: int) -> BeamEvent:
        """What the event of `beam`, at its threshold now, does to it."""
        ...

    def advance(self, beam: int, event: BeamEvent) -> None:
        """Take `event` of `beam` (applied by the solver) into the law's state: the
        thresholds of the beam's next event, if it has one."""
        ...

    def state(self) -> object:
        """A copy of the per-beam state (None if the law keeps none), for
        :meth:`failure_index` at an earlier state (the peak)."""
        ...

    def failure_index(self, deformation: np.ndarray, state: object = None) -> np.ndarray:
        """The failure index ``P`` (m,) of the beams at the mode deformations
        `deformation` (3 m,: mechanical, the eigenstrain's taken away), with the law's
        per-beam `state` then (:meth:`state`; None: now). Only intact beams' values
        mean anything."""
        ...


class FailureLaw(Protocol):
    """A failure law as a study gives it: its name, its parameters, its tables.

    Attributes
    ----------
    name : str
        The value of ``[failure] law`` that selects it.
    fracture_energy : float or None
        ``G_F`` (N/m) that a beam dissipates per unit of facet area, if the law sets one.
    """

    name: str
    fracture_energy: float | None

    def on(self, lattice, criterion: FailureCriterion) -> BeamFailure:
        """Its state on `lattice` with the failure `criterion` (thresholds per beam or
        shared), every beam intact and unchanged. Raises
        :class:`~beamparticle.errors.InputError` naming the key if the law cannot hold
        on this lattice."""
        ...

    def summary(self, result, rows: np.ndarray) -> dict:
        """What a run's summary says of this law, from the `result` (a
        :class:`~beamparticle.lattice.stages.FractureResult`) and the event `rows` (a
        mask) of the stage reported: keys with units, nothing for a law with nothing to
        add to the counts of breaks."""
        ...
