"""The skeleton as lines: junction thinning, branch walks, spurs, gap bridges."""

import numpy as np
import pytest
from skimage.measure import euler_number, label
from skimage.morphology import skeletonize

from beamparticle.imaging.gaps import (
    bridge_gaps,
    neighbour_count,
    prune_spurs,
    thin_junctions,
    trace_branches,
)


def lines(shape, *segments):
    """A thinned one-pixel skeleton of digital segments ``((r0, c0), (r1, c1))``."""
    from skimage.draw import line

    image = np.zeros(shape, dtype=bool)
    for (r0, c0), (r1, c1) in segments:
        rows, cols = line(r0, c0, r1, c1)
        image[rows, cols] = True
    return thin_junctions(image)


def connected(skeleton, a, b):
    parts = label(skeleton, connectivity=2)
    return parts[a] > 0 and parts[a] == parts[b]


def test_thinning_removes_corners_and_clusters_and_keeps_the_topology():
    rng = np.random.default_rng(0)
    blobs = np.zeros((120, 120), dtype=bool)
    for r, c in rng.integers(10, 110, size=(12, 2)):
        blobs[r - 6 : r + 6, c - 1 : c + 2] = True
        blobs[r - 1 : r + 2, c - 6 : c + 6] = True
    skeleton = skeletonize(blobs)
    skeleton[50:52, 20:22] = True  # a 2 x 2 cluster
    skeleton[60, 20:30] = skeleton[61, 29:40] = True  # a staircase corner
    thinned = thin_junctions(skeleton)
    assert euler_number(thinned, connectivity=2) == euler_number(skeleton, connectivity=2)
    assert label(~thinned, connectivity=1).max() == label(~skeleton, connectivity=1).max()
    assert thinned[50:52, 20:22].sum() < 4 and not (thinned[60, 29] and thinned[61, 29])
    # every pixel left with three neighbours or more is needed for the topology
    count = neighbour_count(thinned)
    for r, c in np.argwhere(count >= 3):
        without = thinned.copy()
        without[r, c] = False
        assert (
            euler_number(without, connectivity=2) != euler_number(thinned, connectivity=2)
            or label(without, connectivity=2).max() != label(thinned, connectivity=2).max()
        )


def test_a_walk_follows_its_branch_to_the_junction():
    # a T: a long bar and a stem of 12 pixels below its middle
    skeleton = lines((40, 60), ((10, 5), (10, 55)), ((11, 30), (22, 30)))
    walk = trace_branches(skeleton, steps=30)
    ends = {tuple(end): i for i, end in enumerate(walk.ends)}
    assert set(ends) == {(10, 5), (10, 55), (22, 30)}
    stem = ends[(22, 30)]
    # the junction is where the stem meets the bar, 11 or 12 pixels up
    assert walk.at_junction[stem] and walk.length[stem] in (11, 12)
    np.testing.assert_allclose(walk.direction[stem], [1.0, 0.0])  # pointing down, out
    left = ends[(10, 5)]
    assert walk.at_junction[left] and walk.length[left] in (24, 25)


def test_short_spurs_go_long_branches_stay():
    skeleton = lines((40, 60), ((10, 5), (10, 55)), ((11, 30), (14, 30)), ((11, 45), (25, 45)))
    pruned = prune_spurs(skeleton, length=6)
    assert not pruned[12:15, 30].any()  # the spur, its junction kept
    assert pruned[11:26, 45].all()  # the 15-pixel branch
    assert connected(pruned, (10, 5), (10, 55))  # the bar, through its junctions


def test_lone_pieces_at_most_the_length_go():
    skeleton = lines((30, 30), ((5, 5), (5, 10)), ((15, 2), (15, 28)))
    pruned = prune_spurs(skeleton, length=6)
    assert not pruned[5].any() and pruned[15, 2:29].all()


def test_stubs_in_voids_go_and_a_line_through_a_void_stays():
    skeleton = lines((40, 60), ((20, 0), (20, 59)), ((21, 15), (30, 15)))
    voids = np.zeros_like(skeleton)
    voids[23:33, 10:21] = True  # a void at the end of the stub, 7 px below the line
    voids[15:26, 40:51] = True  # a void the line passes through
    pruned = prune_spurs(skeleton, length=3, voids=voids)
    # the stub is all inside the void but for two pixels: it is a spur of the void
    assert not pruned[22:31, 15].any()
    assert connected(pruned, (20, 0), (20, 59))


def test_a_gap_along_a_crack_is_bridged():
    skeleton = lines((40, 100), ((20, 5), (20, 45)), ((20, 52), (20, 95)))
    bridged, ends, bridges = bridge_gaps(
        skeleton, reach=10, angle=30, min_branch=5, direction_length=10
    )
    # both sides of the gap, and both outer ends to the frame, 5 and 4 px away
    assert bridged[20, :].all()
    assert bridges == 4 and ends == 4


def test_a_gap_longer_than_the_reach_stays_open():
    skeleton = lines((40, 100), ((20, 20), (20, 45)), ((20, 60), (20, 80)))
    bridged, _, bridges = bridge_gaps(
        skeleton, reach=10, angle=30, min_branch=5, direction_length=10
    )
    assert bridges == 0 and not bridged[20, 46:60].any()


def test_a_crack_beside_an_end_but_out_of_its_cone_is_not_joined():
    # an end at (20, 40) heading right; a parallel crack 6 px above it, not ahead
    skeleton = lines((40, 100), ((20, 25), (20, 40)), ((14, 30), (14, 80)), ((30, 60), (30, 90)))
    bridged, _, _ = bridge_gaps(skeleton, reach=8, angle=30, min_branch=5, direction_length=10)
    assert not bridged[15:20, 30:50].any()


def test_a_crack_ending_short_of_another_is_joined_to_it():
    # the stem of a T stops 5 px short of the bar
    skeleton = lines((40, 60), ((5, 5), (5, 55)), ((11, 30), (30, 30)))
    bridged, _, bridges = bridge_gaps(
        skeleton, reach=10, angle=30, min_branch=5, direction_length=10
    )
    assert bridges >= 1 and bridged[5:12, 30].all()


def test_a_crack_ending_near_the_border_goes_on_to_it():
    skeleton = lines((40, 60), ((20, 3), (20, 55)))
    bridged, _, _ = bridge_gaps(skeleton, reach=6, angle=30, min_branch=5, direction_length=10)
    assert bridged[20, :].all()
    # the image is now cut in two: two surface regions
    assert label(~bridged, connectivity=1).max() == 2


@pytest.mark.parametrize("reach", [0, 0.0])
def test_no_reach_no_bridge(reach):
    skeleton = lines((20, 40), ((10, 5), (10, 15)), ((10, 18), (10, 30)))
    bridged, _, bridges = bridge_gaps(
        skeleton, reach=reach, angle=30, min_branch=3, direction_length=5
    )
    assert bridges == 0
    np.testing.assert_array_equal(bridged, skeleton)


def test_a_branch_shorter_than_the_mask_is_wide_is_a_spur():
    """Thinning a wide crack's bumpy mask leaves spurs as long as the crack is wide."""
    skeleton = np.zeros((60, 120), dtype=bool)
    skeleton[30, 5:115] = True
    skeleton[22:30, 40] = True  # 8 px branch: a bump of a 10 px wide mask
    skeleton[10:30, 80] = True  # 20 px branch: a crack branching off
    skeleton = thin_junctions(skeleton)
    width = np.full(skeleton.shape, 10.0)
    pruned = prune_spurs(skeleton, length=3, width=width)
    assert not pruned[22:29, 40].any() and pruned[10:29, 80].all()
    assert prune_spurs(skeleton, length=3)[22:29, 40].all()  # without the width, kept
