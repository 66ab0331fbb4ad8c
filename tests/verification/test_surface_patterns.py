"""Crack patterns of a drying skin under its restraints (:mod:`beamparticle.lattice.skin`).

- Free edges of a bonded skin: within one shear-lag length of an edge the stress
  normal to it vanishes, so the cracks there run at right angles to it.
- Wall on slab: an unbonded skin held along its bottom edge cracks first at that edge,
  and the cracks that grow from it run up, at right angles to it (the angle
  distribution peaks at 90 degrees; near the ends of the wall they lean).
- Shear-lag scaling: the crack spacing of a bonded skin scales with
  ``sqrt(E h / k)``: four times the foundation stiffness, half the spacing.
"""

import numpy as np
import pytest

from beamparticle.geometry.specimen import Specimen
from beamparticle.lattice.calibration import calibrate
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.model import build_lattice
from beamparticle.lattice.skin import (
    SkinRestraint,
    run_skin,
    shear_lag_length,
    shear_lag_stiffness,
)

E, NU = 34e9, 0.2
CRITICAL_STRAIN = 1.2e-4
LAW = ContactLaw(0.3)
CELL = 0.001


def skin(width, height, depth, seed):
    properties = calibrate(E, NU)
    lattice = build_lattice(
        Specimen(width, height, depth),
        CELL,
        rng=np.random.default_rng(seed),
        beam_modulus=properties.beam_modulus,
        inertia_factor=properties.inertia_factor,
    )
    criterion = FailureCriterion(CRITICAL_STRAIN, 2e-3).with_scatter(
        lattice.n_beams, 8.0, rng=np.random.default_rng(100 + seed)
    )
    return lattice, criterion


def facet_directions(lattice, beams):
    """Facet vectors (k, 2), midpoints (k, 2) and lengths (k,) of `beams`."""
    segments = lattice.facet_points[beams]
    vector = segments[:, 1] - segments[:, 0]
    return vector, segments.mean(axis=1), np.linalg.norm(vector, axis=1)


@pytest.mark.parametrize("seed", [1, 2])
def test_cracks_meet_the_free_edges_of_a_bonded_skin_at_right_angles(seed):
    depth = 0.005
    lattice, criterion = skin(0.06, 0.06, depth, seed)
    k = shear_lag_stiffness(E, NU, depth)
    reach = shear_lag_length(lattice.beam_modulus, depth, k)
    result = run_skin(
        lattice, criterion, LAW, SkinRestraint(k), np.full(lattice.n_beams, -CRITICAL_STRAIN)
    )
    vector, middle, length = facet_directions(lattice, np.flatnonzero(~result.intact))
    xmin, ymin, xmax, ymax = lattice.specimen.bounds
    distance = np.stack(
        [middle[:, 0] - xmin, xmax - middle[:, 0], middle[:, 1] - ymin, ymax - middle[:, 1]]
    )
    near = distance < reach
    one_edge = near.sum(axis=0) == 1  # corners left out
    to_x = np.degrees(np.arctan2(np.abs(vector[:, 1]), np.abs(vector[:, 0])))
    # angle between the crack (facet) and its edge: left and right edges run along y
    angle = np.where(np.argmax(near, axis=0) < 2, 90.0 - to_x, to_x)[one_edge]
    assert angle.size >= 30
    shares = np.histogram(angle, bins=[0, 30, 60, 90.001], weights=length[one_edge])[0]
    shares = shares / shares.sum()
    # the distribution peaks at 90 degrees (isotropic cracks: a third in each bin)
    assert shares[2] == shares.max() and shares[2] > 0.5


def test_a_wall_on_its_slab_cracks_at_the_base_then_up_from_it():
    lattice, criterion = skin(0.12, 0.06, 0.005, seed=1)
    result = run_skin(
        lattice,
        criterion,
        LAW,
        SkinRestraint(0.0, held_edges=("bottom",)),
        np.full(lattice.n_beams, -2 * CRITICAL_STRAIN),
    )
    _, first, _ = facet_directions(lattice, result.broken_order[:30])
    assert np.all(first[:, 1] < 3 * CELL), "the first cracks are at the held edge"
    # above the damaged band along the base, the cracks run up from it: the
    # length-weighted angle between cracks and the base peaks at 90 degrees
    vector, middle, length = facet_directions(lattice, np.flatnonzero(~result.intact))
    up = middle[:, 1] > 3 * CELL
    assert up.sum() >= 50
    angle = np.degrees(np.arctan2(np.abs(vector[up, 1]), np.abs(vector[up, 0])))
    shares = np.histogram(angle, bins=[0, 30, 60, 90.001], weights=length[up])[0]
    assert shares[2] == shares.max()


def spacing(depth_stiffness_factor, seed, size=0.07, depth=0.005):
    """Mean crack spacing ``2 / (crack length per unit area)`` (m) of a bonded skin at
    the mean critical strain, with the foundation stiffness of shear-lag
    length 10 mm times `depth_stiffness_factor` ** -1/2."""
    lattice, criterion = skin(size, size, depth, seed)
    k = lattice.beam_modulus * depth / 0.01**2 * depth_stiffness_factor
    result = run_skin(
        lattice,
        criterion,
        LAW,
        SkinRestraint(k),
        np.full(lattice.n_beams, -CRITICAL_STRAIN),
    )
    density = lattice.facet_length[~result.intact].sum() / size**2
    return 2.0 / density


@pytest.mark.slow
def test_four_times_the_foundation_stiffness_halves_the_crack_spacing():
    ratios = [spacing(4.0, seed) / spacing(1.0, seed) for seed in (1, 2, 3)]
    assert np.mean(ratios) == pytest.approx(0.5, rel=0.15)
