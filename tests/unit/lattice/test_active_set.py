"""The contact active-set rule on hand-made point states."""

from types import SimpleNamespace

import numpy as np

from beamparticle.lattice.active_set import ContactValues, contact_changes
from beamparticle.lattice.contact import OPEN, SLIP, STICK


def points(status, plastic=None, sign=None, mu=0.3):
    n = len(status)
    return SimpleNamespace(
        friction=np.full(n, mu),
        status=np.array(status, dtype=np.int8),
        plastic_slip=np.zeros(n) if plastic is None else np.array(plastic, dtype=float),
        slip_sign=np.zeros(n) if sign is None else np.array(sign, dtype=float),
        tangential_stiffness=np.full(n, 1e6),
    )


def values(gap=0.0, normal=0.0, tangential=0.0, slide=0.0, rates=(0.0, 0.0, 0.0, 0.0), n=1):
    def pair(value, rate):
        return np.full(n, float(value)), np.full(n, float(rate))

    return ContactValues(
        gap=pair(gap, rates[0]),
        normal=pair(normal, rates[1]),
        tangential=pair(tangential, rates[2]),
        slide=pair(slide, rates[3]),
    )


def decide(state, vals, lam=0.0):
    return contact_changes(state, vals, lam, force_floor=1e-9, gap_floor=1e-15)


def test_penetrating_open_point_closes_sticking_and_unloaded_in_shear():
    changes, _ = decide(points([OPEN]), values(gap=-1e-9, slide=2e-6))
    assert list(changes.status) == [STICK]
    assert changes.plastic_slip[0] == 2e-6  # F_t = k_t (g_t - g_p) starts at zero


def test_closed_point_in_tension_opens():
    changes, _ = decide(points([STICK]), values(normal=-5.0))
    assert list(changes.status) == [OPEN]


def test_sticking_point_beyond_coulomb_slips_in_the_force_direction():
    changes, _ = decide(points([STICK]), values(normal=10.0, tangential=-3.5))
    assert list(changes.status) == [SLIP] and changes.slip_sign[0] == -1.0
    assert decide(points([STICK]), values(normal=10.0, tangential=2.9))[0] is None


def test_at_a_threshold_the_rate_decides():
    # just touching (gap 0): closes only if pressed further
    assert decide(points([OPEN]), values(gap=0.0, rates=(-1.0, 0, 0, 0)))[0] is not None
    assert decide(points([OPEN]), values(gap=0.0, rates=(+1.0, 0, 0, 0)))[0] is None
    # exactly at mu N: slips only if the shear grows faster than mu N
    at_limit = values(normal=10.0, tangential=3.0, rates=(0, 1.0, 0.5, 0))
    assert list(decide(points([STICK]), at_limit)[0].status) == [SLIP]
    unloading = values(normal=10.0, tangential=3.0, rates=(0, 1.0, 0.1, 0))
    assert decide(points([STICK]), unloading)[0] is None


def test_slip_that_would_reverse_sticks_again_keeping_its_elastic_shear():
    state = points([SLIP], plastic=[1e-6], sign=[1.0])
    # F_t = mu N = 3, slide 5e-6, so the current plastic slip is 5e-6 - 3 / 1e6 = 2e-6
    reversing = values(normal=10.0, tangential=3.0, slide=5e-6, rates=(0, 0, 0, -1e-3))
    changes, _ = decide(state, reversing)
    assert list(changes.status) == [STICK]
    assert np.isclose(changes.plastic_slip[0], 2e-6)


def test_rate_decisions_switch_one_point_at_a_time():
    state = points([OPEN, OPEN, OPEN])
    changes, _ = decide(state, values(gap=0.0, rates=(-1.0, 0, 0, 0), n=3))
    assert list(changes.points) == [0]
    # values out of bounds all switch together
    changes, _ = decide(state, values(gap=-1e-9, n=3))
    assert list(changes.points) == [0, 1, 2]


def test_held_points_keep_their_state_and_are_reported():
    """A sticking point whose friction is exceeded (it would slip) keeps sticking."""
    held = np.array([True])
    changes, wanted = contact_changes(
        points([STICK], mu=0.3),
        values(normal=10.0, tangential=5.0),
        0.0,
        force_floor=1e-9,
        gap_floor=1e-15,
        held=held,
    )
    assert changes is None and wanted


def test_a_frictionless_point_closes_sliding_and_never_sticks():
    changes, _ = decide(points([OPEN], mu=0.0), values(gap=-1e-9, slide=2e-6))
    assert list(changes.status) == [SLIP]
    # a frictionless sliding point whose slide reverses keeps sliding
    reversing = values(normal=10.0, tangential=0.0, slide=5e-6, rates=(0, 0, 0, -1e-3))
    assert decide(points([SLIP], plastic=[1e-5], sign=[1.0], mu=0.0), reversing)[0] is None


def test_the_most_tensile_point_opens_first_when_asked():
    """Three closed points pull (a support lifted off by a loading plate that pulls the
    beam up, which pulls hardest): by index, the support would open first; tension
    first puts the plate's point at the head, then the others by tension."""
    state = points([STICK, STICK, STICK, OPEN])
    vals = ContactValues(
        gap=(np.array([0.0, 0.0, 0.0, -1e-9]), np.zeros(4)),
        normal=(np.array([-1.0, -40.0, -3.0, 0.0]), np.zeros(4)),
        tangential=(np.zeros(4), np.zeros(4)),
        slide=(np.zeros(4), np.zeros(4)),
    )
    by_index, _ = decide(state, vals)
    assert list(by_index.points) == [0, 1, 2, 3]
    first, _ = contact_changes(
        state, vals, 0.0, force_floor=1e-9, gap_floor=1e-15, tension_first=True
    )
    assert list(first.points) == [1, 2, 0, 3]
    assert list(first.status) == [OPEN, OPEN, OPEN, STICK]


def test_a_held_point_still_opens_when_it_pulls():
    """The flip limit holds a point's state, but never keeps it closed in tension."""
    state = points([STICK, STICK])
    vals = values(normal=-5.0, n=2)
    changes, wanted = contact_changes(
        state, vals, 0.0, force_floor=1e-9, gap_floor=1e-15, held=np.array([True, False])
    )
    assert list(changes.points) == [0, 1] and not wanted


def test_a_held_point_still_closes_when_it_is_penetrated():
    """The flip limit holds a point's state, but never keeps it open through a body."""
    state = points([OPEN, OPEN])
    vals = values(gap=-1e-6, n=2)
    changes, wanted = contact_changes(
        state, vals, 0.0, force_floor=1e-9, gap_floor=1e-15, held=np.array([True, False])
    )
    assert list(changes.points) == [0, 1] and not wanted
