"""Saw-tooth softening of lattice beams (``[failure] law = "sawtooth"``): the fracture
energy as a parameter.

A brittle beam (the default, :mod:`.brittle`) breaks at once when its failure index
reaches 1. With :class:`SawtoothLaw` a beam instead loses its stiffness in ``teeth``
steps, as in sequentially linear analysis (Rots, Belletti and Invernizzi 2008, Eng. Fract. Mech.
75; the low-rank form of Pari, Swart and Hendriks 2020 is what the event-driven solver's
factor updates already do): tooth ``k`` (``k = 0 .. n - 1``) has the stiffness
``r_k k_0`` (all three modes) and the thresholds ``x_k eps_cr`` and ``x_k theta_cr``;
when the failure index reaches 1 at tooth ``k < n - 1`` the beam drops to tooth
``k + 1`` (an event, like a break, at a fixed load), and at the last tooth it is
removed and its facet becomes a contact point as a brittle beam's does.

The teeth lie on a linear softening envelope of the axial stress ``sigma = E_b eps``:

    sigma_env(eps) = f_t (eps_u - eps) / (eps_u - eps_cr),  f_t = E_b eps_cr,

and, as in sequentially linear analysis, each tooth divides the stiffness by the same
factor ``a``: ``r_k = a^-k`` (``r_0 = 1``). Tooth ``k`` ends where its secant
``r_k E_b eps`` meets the envelope, at ``eps_k = x_k eps_cr`` with

    x_k = x_u / (1 + r_k (x_u - 1)),    x_u = eps_u / eps_cr,

and ``a`` puts the last tooth at the envelope's stress ``f_t / n`` (where a brittle
beam's stress would be after the ``n - 1`` equal steps down of a uniform saw-tooth):
``r_{n-1} (x_u - (x_u - 1) / n) = 1 / n``. Right after tooth ``k`` the stress is ``1 / a``
of the envelope's: the ripple ``1 - 1 / a`` is the same at every tooth but the last
(:attr:`Teeth.ripple`), and the first teeth keep the beam stiff near its peak. (Teeth
equally spaced in strain along so long an envelope would drop the beam to a few per
cent of its stiffness at the first one: at 2 mm cells ``x_u`` is about 200, and a
specimen in tension then softens all over before it localises.) A beam pulled in
tension along its axis dissipates, per unit volume,

    g(x_u) = E_b eps_cr^2 / 2 * sum_k (r_k - r_{k+1}) x_k^2,     r_n = 0,

the areas between successive secants: less than the area under the envelope by the
ripple of the saw-tooth. Each beam's ``x_u`` is solved so that ``g(x_u) A l = G_F A``:
the beam of length ``l`` and section ``A = facet_length x thickness`` dissipates
``G_F`` times its facet area whatever the cell size (the lattice analogue of a crack
band), exactly for any number of teeth; the number of teeth sets the ripple. This
needs ``G_F >= E_b eps_cr^2 l / 2`` (the elastic energy of the beam at its threshold: a
beam too long for its fracture energy would snap back on its own), checked.

In bending the thresholds and the stiffnesses follow the same teeth: the energy of a
beam failing by rotation is not ``G_F A`` (the criterion mixes the modes); the
specimen tests report the energy dissipated as it is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from beamparticle.errors import InputError
from beamparticle.lattice.beam import strain_and_rotation
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.laws.base import REMOVAL, BeamEvent

__all__ = ["SawtoothLaw", "SawtoothBeams", "Teeth"]


@dataclass(frozen=True)
class Teeth:
    """The teeth of every beam.

    Attributes
    ----------
    threshold_ratio : ndarray
        (m, n) ``x_k``: the thresholds of tooth ``k`` over the intact beam's.
    stiffness_ratio : ndarray
        (m, n) ``r_k``: the stiffness of tooth ``k`` over the intact beam's (column 0 is 1).
    ultimate_strain_ratio : ndarray
        (m,) ``eps_u / eps_cr`` of each beam's envelope.
    """

    threshold_ratio: np.ndarray
    stiffness_ratio: np.ndarray
    ultimate_strain_ratio: np.ndarray

    @property
    def count(self) -> int:
        """The number of teeth ``n`` (the last removes the beam)."""
        return self.threshold_ratio.shape[1]

    @property
    def ripple(self) -> np.ndarray:
        """(m,) the largest dip of the saw-tooth below the envelope, over ``f_t``.

        Just after tooth ``k`` the stress ``r_{k+1} E_b eps_k`` lies below the envelope's
        ``sigma_env(eps_k) = r_k E_b eps_k`` by ``(r_k - r_{k+1}) x_k`` times ``f_t``.
        """
        x, r = self.threshold_ratio, self.stiffness_ratio
        following = np.concatenate([r[:, 1:], np.zeros((len(r), 1))], axis=1)
        return np.max((r - following) * x, axis=1)


def _teeth_on_envelope(ultimate: np.ndarray, teeth: int) -> tuple[np.ndarray, np.ndarray]:
    """(r, x), each (m, n): the stiffness and threshold ratios of the teeth of envelopes
    of ultimate strain ratios `ultimate` (``x_u``, (m,))."""
    last = (1.0 / teeth) / (ultimate - (ultimate - 1.0) / teeth)  # r_{n-1}
    k = np.arange(teeth)
    r = last[:, None] ** (k / (teeth - 1.0))  # a^-k with a = r_{n-1}^(-1 / (n - 1))
    x = ultimate[:, None] / (1.0 + r * (ultimate[:, None] - 1.0))
    return r, x


def _dissipation(ultimate: np.ndarray, teeth: int) -> np.ndarray:
    """``sum_k (r_k - r_{k+1}) x_k^2`` for each ``x_u`` (energy / (E eps_cr^2 / 2))."""
    r, x = _teeth_on_envelope(ultimate, teeth)
    following = np.concatenate([r[:, 1:], np.zeros((len(r), 1))], axis=1)
    return np.sum((r - following) * x * x, axis=1)


@dataclass(frozen=True)
class SawtoothLaw:
    """Saw-tooth softening with the fracture energy `fracture_energy` (J/m^2 = N/m).

    Attributes
    ----------
    fracture_energy : float
        ``G_F`` (N/m): the energy a beam dissipates per unit of facet area.
    teeth : int
        The number of stiffness reductions per beam, the last removing the beam (at
        least 2).
    """

    name: ClassVar[str] = "sawtooth"

    fracture_energy: float
    teeth: int = 10

    def __post_init__(self) -> None:
        if not self.fracture_energy > 0:
            raise ValueError(f"fracture_energy must be positive, got {self.fracture_energy!r}")
        if self.teeth < 2:  # one tooth is the brittle beam: no energy to set
            raise ValueError(f"teeth must be at least 2, got {self.teeth!r}")

    def teeth_of(self, young, length, critical_strain) -> Teeth:
        """Return the teeth of beams of modulus `young` (Pa), `length` (m) and threshold
        `critical_strain` (scalars or one per beam).

        Raises :class:`~beamparticle.errors.InputError` (key ``failure.fracture_energy``)
        naming the longest beam if a beam cannot dissipate
        ``G_F`` (``G_F < E eps_cr^2 l / 2``).

        >>> teeth = SawtoothLaw(100.0, teeth=4).teeth_of(30e9, [0.002], 1e-4)
        >>> float(teeth.stiffness_ratio[0, 0]), teeth.count
        (1.0, 4)
        """
        young, length, strain = np.broadcast_arrays(
            np.asarray(young, dtype=float),
            np.asarray(length, dtype=float),
            np.asarray(critical_strain, dtype=float),
        )
        young, length, strain = (np.ravel(a) for a in (young, length, strain))
        # g(s) / (E eps_cr^2 / 2) that the beam must dissipate; g(0) = 1: brittle
        target = 2.0 * self.fracture_energy / (young * strain**2 * length)
        if np.any(target < 1.0):
            worst = int(np.argmin(target))
            raise InputError(
                f"a beam {length[worst]:g} m long stores {1 / target[worst]:.3g} times "
                f"{self.fracture_energy:g} N/m at its threshold: it cannot soften; expected "
                "a larger fracture energy or smaller cells",
                key="failure.fracture_energy",
            )
        n = self.teeth
        # g grows with x_u from g(1) = 1 (brittle): bracket, then bisect to round-off
        low = np.ones_like(target)
        high = np.maximum(2.0 * target, 2.0)
        while np.any(short := _dissipation(high, n) < target):
            high[short] *= 2.0
        for _ in range(200):
            middle = 0.5 * (low + high)
            below = _dissipation(middle, n) < target
            low = np.where(below, middle, low)
            high = np.where(below, high, middle)
            if np.all(high - low <= 1e-15 * high):
                break
        ultimate = 0.5 * (low + high)
        stiffness, threshold = _teeth_on_envelope(ultimate, n)
        return Teeth(
            threshold_ratio=threshold, stiffness_ratio=stiffness, ultimate_strain_ratio=ultimate
        )

    def on(self, lattice, criterion: FailureCriterion) -> SawtoothBeams:
        """The softening beams of `lattice` under `criterion`, each at its first tooth.

        Raises :class:`~beamparticle.errors.InputError` (key ``failure.fracture_energy``)
        if a beam cannot dissipate ``G_F`` (:meth:`teeth_of`).
        """
        teeth = self.teeth_of(lattice.beam_modulus, lattice.beam_length, criterion.critical_strain)
        return SawtoothBeams(lattice, teeth, criterion)

    def summary(self, result, rows: np.ndarray) -> dict:
        """The teeth of the event `rows` and the energy dissipated by mechanism (J,
        totals of the run), when beams softened (nothing otherwise)."""
        soften = result.kind == "soften"
        if not soften.any():
            return {}
        removal = result.released_energy[-1] - result.softening_released_energy
        return {
            "n_soften_events": int(np.count_nonzero(soften & rows)),
            "dissipated_energy_in_beams_J": result.beam_dissipated_energy,
            "dissipated_energy_softening_J": result.softening_released_energy,
            "dissipated_energy_removal_J": removal - result.contact_released_energy,
            "dissipated_energy_contact_switches_J": result.contact_released_energy,
            "dissipated_energy_friction_J": float(result.friction_dissipation[-1]),
        }


class SawtoothBeams:
    """The softening beams of a lattice: each beam's tooth and the thresholds of its
    next event (those of its tooth, scaled by the stage's factor).

    Attributes
    ----------
    teeth : Teeth
        The teeth of every beam.
    tooth : ndarray
        (m,) the tooth each beam is at (``0 .. n - 1``).
    criterion : FailureCriterion
        The thresholds of each beam's next event, per beam.
    """

    def __init__(self, lattice, teeth: Teeth, criterion: FailureCriterion):
        self.lattice = lattice
        self.teeth = teeth
        self.base = criterion
        self.tooth = np.zeros(lattice.n_beams, dtype=np.int64)
        self.threshold_factor = 1.0
        self.criterion = self._at_teeth(self.tooth)

    def _at_teeth(self, tooth: np.ndarray) -> FailureCriterion:
        """The criterion with each beam's thresholds at its `tooth`, in this stage."""
        base = self.base.scaled(self.threshold_factor)
        ratio = self.teeth.threshold_ratio[np.arange(self.lattice.n_beams), tooth]
        return FailureCriterion(
            np.broadcast_to(base.critical_strain, ratio.shape) * ratio,
            np.broadcast_to(base.critical_rotation, ratio.shape) * ratio,
            base.strain_exponent,
            base.rotation_exponent,
        )

    def start_stage(self, threshold_factor: float) -> None:
        self.threshold_factor = threshold_factor
        self.criterion = self._at_teeth(self.tooth)

    def next_event(self, beam: int) -> BeamEvent:
        """The next tooth (its stiffness over this one's), or the removal at the last."""
        k = int(self.tooth[beam])
        if k == self.teeth.count - 1:
            return REMOVAL
        stiffness = self.teeth.stiffness_ratio[beam]
        return BeamEvent(float(stiffness[k + 1] / stiffness[k]))

    def advance(self, beam: int, event: BeamEvent) -> None:
        """Move `beam` to its next tooth: its thresholds grow to that tooth's."""
        if event.removes:
            return
        k = int(self.tooth[beam])
        self.tooth[beam] = k + 1
        growth = self.teeth.threshold_ratio[beam, k + 1] / self.teeth.threshold_ratio[beam, k]
        self.criterion.critical_strain[beam] *= growth
        self.criterion.critical_rotation[beam] *= growth

    def state(self) -> np.ndarray:
        """A copy of each beam's tooth."""
        return self.tooth.copy()

    def failure_index(self, deformation: np.ndarray, state: object = None) -> np.ndarray:
        """The failure index with the measures of the deformation (a softened beam's
        forces depend on its tooth then) and the thresholds of the teeth of `state`."""
        criterion = self._at_teeth(self.tooth if state is None else state)
        strain, rotation = strain_and_rotation(
            deformation.reshape(-1, 3), self.lattice.beam_length
        )
        return criterion.index(strain, rotation)
