"""Cleaning: specks, holes, air voids, gap closing, skeleton."""

import numpy as np
import pytest
from skimage.measure import euler_number, label

from beamparticle.errors import InputError
from beamparticle.imaging.clean import (
    close_gaps,
    dilate,
    erode,
    fill_enclosed,
    fill_small_holes,
    remove_short,
    remove_specks,
    remove_voids,
    shape_measures,
    skeleton,
    thick_parts,
    void_cores,
)


def test_specks_at_most_the_area_are_removed():
    cracks = np.zeros((40, 40), dtype=bool)
    cracks[2:6, 2:7] = True  # 20 px
    cracks[10:13, 10:17] = True  # 21 px
    rows = np.arange(14, 40)
    cracks[rows, rows - 14] = True  # a diagonal crack of 26 px, 8-connected
    cleaned = remove_specks(cracks, max_area=20)
    assert not cleaned[2:6, 2:7].any()
    assert cleaned[10:13, 10:17].all()
    assert cleaned[rows, rows - 14].all()
    assert remove_specks(cracks, max_area=19).sum() == cracks.sum()


def test_holes_at_most_the_area_are_filled():
    cracks = np.ones((30, 30), dtype=bool)
    cracks[3:7, 3:8] = False  # 20 px hole
    cracks[15:18, 15:22] = False  # 21 px hole
    filled = fill_small_holes(cracks, max_area=20)
    assert filled[3:7, 3:8].all()
    assert not filled[15:18, 15:22].any()


def test_closing_bridges_short_gaps_only():
    cracks = np.zeros((40, 80), dtype=bool)
    cracks[19:22, 5:30] = True
    cracks[19:22, 33:50] = True  # gap of 3 px
    cracks[19:22, 62:75] = True  # gap of 12 px
    closed = close_gaps(cracks, radius=3)
    assert closed[20, 30:33].all()  # bridged (a disk pokes into the gap's edges)
    assert not closed[:, 55:58].any()
    assert np.all(closed >= cracks)  # closing only adds
    assert label(closed, connectivity=2).max() == 2
    assert not close_gaps(cracks, radius=0)[19:22, 30:33].any()
    assert not close_gaps(cracks, radius=1)[19:22, 30:33].all()


def test_closing_keeps_cracks_at_the_border():
    cracks = np.zeros((20, 20), dtype=bool)
    cracks[:, 0:2] = True
    np.testing.assert_array_equal(close_gaps(cracks, radius=4), cracks)


def test_closing_radius_larger_than_the_image():
    with pytest.raises(InputError, match="closing_radius: expected a closing disk smaller"):
        close_gaps(np.zeros((20, 40), dtype=bool), radius=10)


def test_skeleton_is_thin_and_keeps_closed_contours():
    cracks = np.zeros((60, 60), dtype=bool)
    cracks[10:15, 10:50] = cracks[45:50, 10:50] = True
    cracks[10:50, 10:15] = cracks[10:50, 45:50] = True  # a thick square ring
    lines = skeleton(cracks)
    assert not (lines[:-1, :-1] & lines[1:, 1:] & lines[:-1, 1:] & lines[1:, :-1]).any()
    assert euler_number(lines, connectivity=2) == euler_number(cracks, connectivity=2) == 0
    assert np.all(cracks[lines])


# ---- air voids ---------------------------------------------------------------------


def test_shape_measures_agree_with_scikit_image():
    from skimage.measure import regionprops
    from skimage.morphology import disk

    labels = np.zeros((60, 60), dtype=int)
    labels[5:18, 5:18] = disk(6)  # a disk
    labels[30:33, 5:40] = 2  # a bar
    labels[40:55, 40:43] = 3  # an L
    labels[52:55, 40:58] = 3
    area, eccentricity, fill = shape_measures(labels)
    for region in regionprops(labels):
        assert area[region.label] == region.area
        assert eccentricity[region.label] == pytest.approx(region.eccentricity, abs=0.01)
    assert fill[1] > 0.95 and fill[2] > 0.95  # a disk and a bar fill their ellipse
    assert fill[3] < 0.5  # an L does not


def test_lone_voids_go_cracks_stay():
    from skimage.morphology import disk

    lines = np.zeros((80, 80), dtype=bool)
    lines[10:19, 10:19] = disk(4)  # a void
    lines[40:47, 10:17] = disk(3)  # two voids touching: still compact
    lines[40:47, 16:23] |= disk(3).astype(bool)
    lines[60:62, 10:40] = True  # a short straight crack
    lines[20:60, 60:62] = True  # a long one
    kept = remove_voids(lines, lines, max_area=100)
    assert not kept[:50, :30].any()
    assert kept[60:62, 10:40].all() and kept[20:60, 60:62].all()
    assert remove_voids(lines, lines, max_area=40)[10:19, 10:19].any()  # too large


def test_a_part_holding_only_voids_goes_even_if_elongated():
    """The line mask may join two voids that the crack pixels keep apart."""
    from skimage.morphology import disk

    cracks = np.zeros((40, 60), dtype=bool)
    cracks[10:19, 10:19] = disk(4)
    cracks[10:19, 30:39] = disk(4)
    lines = cracks.copy()
    lines[13:16, 14:35] = True  # a band between them: an elongated part
    assert not remove_voids(lines, cracks, max_area=100).any()


def test_a_void_on_a_crack_is_found_and_a_junction_is_not():
    from skimage.morphology import disk

    cracks = np.zeros((80, 120), dtype=bool)
    cracks[39:42, :] = True  # a crack 3 px wide
    cracks[:40, 79:82] = True  # a second one meeting it: a T junction at column 80
    cracks[33:48, 23:38] |= disk(7).astype(bool)  # a void of 15 px on the first crack
    lines = np.zeros_like(cracks)
    lines[40, :] = lines[:40, 80] = True
    voids = void_cores(cracks, lines, within=cracks, max_area=300)
    assert voids[40, 30] and voids[35:46, 25:36].any()
    assert not voids[35:46, 70:90].any()
    assert not void_cores(cracks, lines, within=cracks, max_area=50).any()


# ---- what the ridge filter finds, told from cracks by shape ---------------------------


def ring(shape, centre, outer, inner):
    rows, cols = np.mgrid[0 : shape[0], 0 : shape[1]]
    distance = np.hypot(rows - centre[0], cols - centre[1])
    return (distance <= outer) & (distance > inner)


def test_the_inside_of_a_wide_crack_between_its_two_edges_is_filled():
    lines = np.zeros((60, 200), dtype=bool)
    lines[20:22, 10:190] = lines[28:30, 10:190] = True  # two edges of a 10 px crack
    lines[20:30, 10:12] = lines[20:30, 188:190] = True  # closed at its ends
    nothing_dark = np.zeros_like(lines)
    filled = fill_enclosed(lines, dark=nothing_dark, max_area=10, max_width=8)
    assert filled[20:30, 10:190].all()  # 6 px wide inside: within the widest crack
    kept = fill_enclosed(lines, dark=nothing_dark, max_area=10, max_width=4)
    assert not kept[23:27, 20:180].any()  # wider than the widest crack: a cell


def test_a_dark_hole_is_a_void_a_light_one_a_cell():
    lines = ring((80, 160), (40, 40), 20, 16) | ring((80, 160), (40, 120), 20, 16)
    dark = np.zeros_like(lines)
    dark[25:56, 25:56] = True  # the left ring holds a dark void
    filled = fill_enclosed(lines, dark=dark, max_area=10, max_width=4)
    assert filled[40, 40] and not filled[40, 120]


def test_thick_parts_are_what_a_disk_twice_the_widest_crack_fits_in():
    lines = np.zeros((120, 200), dtype=bool)
    lines[50:56, :] = True  # a crack 6 px wide
    rows, cols = np.mgrid[0:120, 0:200]
    lines |= np.hypot(rows - 53, cols - 100) <= 15  # a void of 30 px on it
    thick = thick_parts(lines, width=16)
    assert thick[53, 100] and thick[53, 90] and not thick[53, 150] and not thick[53, 10]
    assert not (thick & ~lines).any()


def test_short_parts_go_and_the_voids_of_long_cracks_stay():
    lines = np.zeros((100, 300), dtype=bool)
    lines[20, 10:290] = True  # a long crack
    lines[60:63, 100:120] = True  # a fragment: 20 px
    thick = np.zeros_like(lines)
    thick[15:26, 140:151] = True  # a void on the long crack
    thick[80:91, 200:211] = True  # a lone void
    lines |= thick
    fragments = remove_short(lines, thick=thick, min_length=50)
    assert fragments.lines[20, 10:290].all() and fragments.lines[15:26, 140:151].all()
    assert not fragments.lines[60:63].any() and not fragments.lines[80:91].any()
    assert fragments.thick[20, 145] and not fragments.thick[85, 205]
    assert fragments.n_removed == 1
    assert fragments.removed_extent == pytest.approx([np.hypot(3, 20)])


def test_erosion_and_dilation_are_by_the_euclidean_disk():
    from scipy import ndimage

    rng = np.random.default_rng(1)
    mask = ndimage.binary_dilation(rng.random((120, 150)) > 0.97, iterations=2)
    for radius in (1, 2.5, 4.2):
        np.testing.assert_array_equal(
            erode(mask, radius), ndimage.distance_transform_edt(mask) > radius
        )
        np.testing.assert_array_equal(
            dilate(mask, radius), ndimage.distance_transform_edt(~mask) <= radius
        )
