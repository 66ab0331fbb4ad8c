"""Which contact points must change state: the active-set rule of the fracture solver.

For a fixed state every contact quantity is affine in the load parameter,
``value = a + lam * b``. At the current load a point's state is inconsistent when

* it is open and its gap is negative (penetration): it closes, sticking (sliding if it
  is frictionless);
* it is closed and its normal force is negative (tension): it opens;
* it sticks and ``|F_t| > mu N``: it slips in the direction of ``F_t``;
* it slips and its plastic slip has run backwards since it was committed, or would run
  backwards as the load grows: it sticks again.

A quantity within round-off of its threshold is *at* the threshold; the rate ``b``
then decides (a point just closed stays closed if it keeps being pressed). Values out
of bounds are all corrected together; changes decided by the rates alone go one at a
time, lowest index first (Murty's least-index rule), which terminates for frictionless
contact where switching all at once can cycle (a whole crack closing at one load).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beamparticle.lattice.contact import OPEN, SLIP, STICK, ContactSet

__all__ = ["ContactValues", "ContactChanges", "contact_changes", "at", "near_zero", "THRESHOLD"]

#: relative tolerance deciding that an affine quantity sits at its threshold
THRESHOLD = 1e-9


def at(pair, lam: float):
    """Value ``a + lam * b`` of an affine pair ``(a, b)``."""
    return pair[0] + lam * pair[1]


def near_zero(pair, lam: float, floor: float) -> np.ndarray:
    """Whether ``a + lam b`` is zero to round-off: relative to its parts, or below `floor`."""
    return np.abs(at(pair, lam)) <= THRESHOLD * (np.abs(pair[0]) + np.abs(lam * pair[1])) + floor


Affine = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True, slots=True)
class ContactValues:
    """Affine contact quantities ``(a, b)``, value ``a + lam b``, per existing point.

    ``normal``: the normal force N (N, positive in compression); ``tangential``: the
    tangential force (N); ``gap`` and ``slide`` (m).
    """

    normal: Affine
    tangential: Affine
    gap: Affine
    slide: Affine


@dataclass(frozen=True)
class ContactChanges:
    """Points (positions in the contact set) to switch, their new states and slips."""

    points: np.ndarray
    status: np.ndarray
    slip_sign: np.ndarray
    plastic_slip: np.ndarray

    def first(self, count: int = 1) -> ContactChanges:
        """Return the changes of the first `count` points only."""
        return ContactChanges(
            self.points[:count],
            self.status[:count],
            self.slip_sign[:count],
            self.plastic_slip[:count],
        )


def contact_changes(
    contacts: ContactSet,
    values,
    lam: float,
    *,
    force_floor: float,
    gap_floor: float,
    held: np.ndarray | None = None,
    tension_first: bool = False,
) -> tuple[ContactChanges | None, bool]:
    """Return the state changes needed at load `lam`, and whether a held point wanted one.

    Parameters
    ----------
    contacts : ContactSet
        The existing contact points and their states.
    values : ContactValues
        The affine contact quantities (:class:`ContactValues`).
        Zero rates mean the rates are unknown (a state solved at one load only): only
        values decide.
    force_floor, gap_floor : float
        Forces (N) and gaps (m) below which values are round-off.
    held : ndarray, optional
        Points that keep their state at this load whatever the rule says.
    tension_first : bool, optional
        Order the changes with the openings of points in tension first, the most
        tensile first (the rule of primal active-set methods, which drop the constraint
        of most negative multiplier), the others by index; otherwise all by index (the
        least-index rule, whose sequence of single switches ends for a frictionless
        contact problem). A loading plate that pulls the beam up after an avalanche
        opens before the supports it lifts the beam off.
    """
    c = contacts
    mu = c.friction
    frictionless = mu == 0
    gap, normal, tangential, slide = values.gap, values.normal, values.tangential, values.slide
    g, n_force, t_force = at(gap, lam), at(normal, lam), at(tangential, lam)
    g_zero = near_zero(gap, lam, gap_floor)
    n_zero = near_zero(normal, lam, force_floor)
    is_open = c.status == OPEN
    close_now = is_open & (g < 0) & ~g_zero
    open_now = ~is_open & (n_force < 0) & ~n_zero
    close = close_now | is_open & g_zero & (gap[1] < 0)
    open_ = open_now | ~is_open & n_zero & (normal[1] < 0)
    # Coulomb: h = |F_t| - mu N <= 0 for sticking points
    excess = np.abs(t_force) - mu * n_force
    # a tangential force at round-off level has no direction: its rate gives it
    t_zero = near_zero(tangential, lam, force_floor)
    direction = np.where(t_zero, np.sign(tangential[1]), np.sign(t_force))
    excess_rate = direction * tangential[1] - mu * normal[1]
    # the scale of the affine parts, whose cancellation sets the round-off of `excess`
    force_scale = (
        np.abs(tangential[0])
        + np.abs(lam * tangential[1])
        + mu * (np.abs(normal[0]) + np.abs(lam * normal[1]))
    )
    excess_zero = np.abs(excess) <= THRESHOLD * force_scale + force_floor
    stick = (c.status == STICK) & ~open_ & ~frictionless
    slip_now = stick & (excess > 0) & ~excess_zero
    to_slip = slip_now | stick & excess_zero & (excess_rate > 0) & (direction != 0)
    # slipping points whose plastic slip runs (or would run) backwards stick again
    k_t = c.tangential_stiffness
    plastic_now = at(slide, lam) - t_force / k_t
    plastic_rate = slide[1] - tangential[1] / k_t
    slide_scale = np.abs(slide[0]) + np.abs(lam * slide[1]) + force_scale / k_t
    backwards = c.slip_sign * (plastic_now - c.plastic_slip) < -(
        THRESHOLD * slide_scale + gap_floor
    )
    to_stick = (
        (c.status == SLIP)
        & ~open_
        & ~frictionless
        & (backwards | (c.slip_sign * plastic_rate < 0))
    )
    new = c.status.copy()
    new[close] = np.where(frictionless[close], SLIP, STICK)
    new[open_] = OPEN
    new[to_slip] = SLIP
    new[to_stick] = STICK
    held_wanted = False
    if held is not None:
        # a held point keeps its state, save that it opens when it pulls and closes
        # when it is penetrated: a plate or a facet never holds in tension nor lets a
        # body through (the flips that cycle are those of friction)
        held = held & ~open_now & ~close_now
        held_wanted = bool(np.any(held & (new != c.status)))
        new[held] = c.status[held]
    changed = np.flatnonzero(new != c.status)
    if changed.size == 0:
        return None, held_wanted
    by_value = (close_now | open_now | slip_now | backwards)[changed]
    changed = changed[by_value] if by_value.any() else changed[:1]
    if tension_first:
        pulls = open_now[changed]
        if pulls.any():
            pulling = changed[pulls]
            pulling = pulling[np.argsort(n_force[pulling], kind="stable")]
            changed = np.r_[pulling, changed[~pulls]]
    # a closing point starts unloaded in shear; one that sticks again keeps its elastic
    # shear (or, if its slip ran backwards, returns to the committed plastic slip)
    plastic = c.plastic_slip.copy()
    plastic[close] = at(slide, lam)[close]
    plastic[to_stick & ~backwards] = plastic_now[to_stick & ~backwards]
    sign = np.where(direction == 0, 1.0, direction)
    return ContactChanges(changed, new[changed], sign[changed], plastic[changed]), held_wanted
