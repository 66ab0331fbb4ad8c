"""Failure laws of lattice beams: what a beam reaching its failure criterion does.

Each law is one module behind one protocol, which the event loop
(:mod:`beamparticle.lattice.fracture`) calls and never looks behind:

``base``      the protocol: :class:`FailureLaw` (a law as ``[failure]`` gives it, which
              builds its per-beam state on a lattice), :class:`BeamFailure` (that state:
              the thresholds of each beam's next event, what the event does, the index
              of a state), :class:`BeamEvent` (a stiffness drop, or the removal)
``brittle``   the beam breaks at once at its criterion (the default)
``sawtooth``  the beam loses its stiffness in teeth on a linear softening envelope,
              dissipating ``G_F`` per unit of facet area, and is removed at the last

:data:`LAWS` lists them by the name ``[failure] law`` gives; docs/lattice.md says how
to add one.
"""

from beamparticle.lattice.laws.base import REMOVAL, BeamEvent, BeamFailure, FailureLaw
from beamparticle.lattice.laws.brittle import BrittleBeams, BrittleLaw
from beamparticle.lattice.laws.sawtooth import SawtoothBeams, SawtoothLaw, Teeth

__all__ = [
    "BeamEvent",
    "BeamFailure",
    "FailureLaw",
    "REMOVAL",
    "BrittleLaw",
    "BrittleBeams",
    "SawtoothLaw",
    "SawtoothBeams",
    "Teeth",
    "LAWS",
]

#: the laws by the name of ``[failure] law``
LAWS: dict[str, type] = {law.name: law for law in (BrittleLaw, SawtoothLaw)}
