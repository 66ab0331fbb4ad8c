"""Brittle beams: a beam reaching its failure criterion breaks, fully and at once.

The default law, and the reference study's. A beam's only event is its removal at
``P = 1`` (:class:`~beamparticle.lattice.failure.FailureCriterion`, scaled by the
stage's threshold factor); its facet then becomes a contact point. The beam gives up
its whole elastic energy; what the rest of the specimen releases at the break is the
solver's to count.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from beamparticle.lattice.beam import ROTATION_PER_ANTISYMMETRIC_MODE
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.laws.base import REMOVAL, BeamEvent

__all__ = ["BrittleLaw", "BrittleBeams"]


@dataclass(frozen=True)
class BrittleLaw:
    """Beams that break at once at their criterion (``[failure] law = "brittle"``)."""

    name: ClassVar[str] = "brittle"
    fracture_energy: ClassVar[None] = None

    def on(self, lattice, criterion: FailureCriterion) -> BrittleBeams:
        """The brittle beams of `lattice` under `criterion`."""
        return BrittleBeams(lattice, criterion)

    def summary(self, result, rows: np.ndarray) -> dict:
        """Nothing: the summary's counts of breaks say it all."""
        return {}


class BrittleBeams:
    """The brittle beams of a lattice: no state but the stage's thresholds."""

    def __init__(self, lattice, criterion: FailureCriterion):
        self.lattice = lattice
        self.base = criterion
        self.criterion = criterion

    def start_stage(self, threshold_factor: float) -> None:
        self.criterion = self.base.scaled(threshold_factor)

    def next_event(self, beam: int) -> BeamEvent:
        return REMOVAL

    def advance(self, beam: int, event: BeamEvent) -> None:
        """Nothing: a removed beam has no next event."""

    def state(self) -> None:
        return None

    def failure_index(self, deformation: np.ndarray, state: object = None) -> np.ndarray:
        """The failure index with the measures read from the mode forces of the intact
        stiffness, as the event loop reads them (a brittle beam keeps its stiffness)."""
        stiffness = self.lattice.mode_stiffness.ravel()
        forces = stiffness * deformation
        strain = forces[0::3] * (1.0 / (stiffness[0::3] * self.lattice.beam_length))
        rotation = forces[2::3] * (ROTATION_PER_ANTISYMMETRIC_MODE / stiffness[2::3])
        return self.criterion.index(strain, rotation)
