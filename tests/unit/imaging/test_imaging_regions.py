"""Labelling and measuring the regions between crack lines."""

import numpy as np
import pytest

from beamparticle.imaging.regions import measure_regions

PIXEL = 1e-4


def grid_skeleton(size=81, step=20):
    """One-pixel lines on rows and columns 0, 20, 40, ... of a size x size image."""
    lines = np.zeros((size, size), dtype=bool)
    lines[::step, :] = True
    lines[:, ::step] = True
    return lines


def test_grid_cells_tile_up_to_the_centre_lines():
    lines = np.zeros((81, 81), dtype=bool)
    lines[20:80:20, :] = lines[:, 20:80:20] = True  # lines across the image, none on its border
    regions = measure_regions(lines, pixel_size=PIXEL, min_area=1)
    # 3 + 3 lines delimit 2 x 2 closed cells; the 12 others are cut by the border
    assert regions.count == 4
    assert regions.n_border == 12
    # 19 x 19 inside plus half of each of the 4 x 19 line pixels around; the junction
    # pixels touch no cell along rows or columns and stay unassigned
    np.testing.assert_allclose(regions.area, (19 * 19 + 4 * 19 / 2) * PIXEL**2)
    np.testing.assert_allclose(regions.equivalent_radius, np.sqrt(regions.area / np.pi))
    # y up from the bottom-left corner: the cell of rows 21-39, cols 21-39 is centred on
    # pixel (30, 30) (with its half lines), x = 30.5 dx, y = (81 - 30.5) dx
    centres = sorted(zip(regions.centroid_x / PIXEL, regions.centroid_y / PIXEL, strict=True))
    assert centres[0] == pytest.approx((30.5, 30.5), abs=0.6)
    assert centres[-1] == pytest.approx((50.5, 50.5), abs=0.6)
    np.testing.assert_allclose(regions.perimeter, 4 * 20 * PIXEL, rtol=0.06)
    np.testing.assert_allclose(regions.bbox_width, 20 * PIXEL, atol=PIXEL)


def test_labels_image_matches_the_table():
    regions = measure_regions(grid_skeleton(), pixel_size=PIXEL, min_area=1)
    assert regions.labels.dtype == np.int32
    assert set(np.unique(regions.labels)) == {0, *regions.label}
    pixels = np.bincount(regions.labels.ravel())[regions.label]
    # grown labels give each line pixel to one side; areas share it: within the lines
    assert np.all(np.abs(pixels - regions.area / PIXEL**2) <= 4 * 20)


def test_small_regions_are_dropped():
    lines = grid_skeleton(size=81, step=20)
    lines[25, 20:41] = True  # cuts a thin 4-px-high strip off a cell
    regions = measure_regions(lines, pixel_size=PIXEL, min_area=100)
    # a crack along the image border closes the cells beside it: 4 x 4 cells kept
    assert regions.n_small == 1 and regions.n_border == 0
    assert regions.count == 16
    kept = measure_regions(lines, pixel_size=PIXEL, min_area=1)
    assert kept.count == 17 and kept.n_small == 0


def test_no_crack_no_region():
    regions = measure_regions(np.zeros((50, 60), dtype=bool), pixel_size=PIXEL, min_area=1)
    assert regions.count == 0 and regions.n_border == 1
    columns = regions.columns()
    assert list(columns) == [
        "label", "area_m2", "equivalent_radius_m", "perimeter_m", "centroid_x_m", "centroid_y_m"
    ]  # fmt: skip
    assert all(column.size == 0 for column in columns.values())


def test_one_pixel_diagonal_line_separates_regions():
    lines = np.zeros((60, 60), dtype=bool)
    ring = np.arange(10, 50)
    lines[ring, 10] = lines[ring, 49] = lines[10, ring] = lines[49, ring] = True
    rows = np.arange(11, 49)
    lines[rows, rows] = True  # 8-connected diagonal: the square's two halves
    regions = measure_regions(lines, pixel_size=PIXEL, min_area=1)
    assert regions.count == 2
    np.testing.assert_allclose(regions.area, regions.area[0])


def test_boundary_share_counts_the_lines_between_two_regions():
    lines = np.zeros((40, 40), dtype=bool)
    lines[10, 10:30] = lines[29, 10:30] = lines[10:30, 10] = lines[10:30, 29] = True  # a loop
    lines[20, 14:25] = True  # a dangling crack inside it
    regions = measure_regions(lines, pixel_size=1.0, min_area=1)
    loop = 4 * 20 - 4
    # a corner pixel touches the inside only at a corner: it is not counted between
    assert regions.boundary_share == pytest.approx((loop - 4) / (loop + 11))
    empty = measure_regions(np.zeros((20, 20), dtype=bool), pixel_size=1.0, min_area=1)
    assert empty.boundary_share == 1.0


def test_a_region_mostly_dark_is_a_void_not_a_cell():
    """The skeleton outlining a void (its ring closed by a bridge) encloses no cell."""
    lines = np.zeros((60, 120), dtype=bool)
    lines[10, 10:110] = lines[50, 10:110] = True
    lines[10:51, 10] = lines[10:51, 60] = lines[10:51, 110] = True  # two squares
    dark = np.zeros_like(lines)
    dark[12:49, 12:59] = True  # the left one is a void's inside
    regions = measure_regions(lines, pixel_size=1e-4, min_area=10, dark=dark)
    assert regions.count == 1 and regions.centroid_x[0] > 6e-3  # the right one
    assert regions.n_small == 1
    assert measure_regions(lines, pixel_size=1e-4, min_area=10).count == 2
