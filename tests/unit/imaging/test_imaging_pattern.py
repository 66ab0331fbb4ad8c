"""Whole-pattern measures: crack length (Kulpa), area fraction, border-corrected density,
the network's quality."""

import numpy as np
import pytest

from beamparticle.imaging.pattern import (
    KULPA_AXIAL,
    KULPA_DIAGONAL,
    crack_area_fraction,
    region_density,
    skeleton_length,
)
from beamparticle.imaging.regions import measure_regions


def test_straight_lines():
    lines = np.zeros((50, 50), dtype=bool)
    lines[10, 5:45] = True
    assert skeleton_length(lines, pixel_size=2.0) == pytest.approx(39 * KULPA_AXIAL * 2.0)
    diagonal = np.eye(30, dtype=bool)
    assert skeleton_length(diagonal, pixel_size=1.0) == pytest.approx(29 * KULPA_DIAGONAL)


def test_corner_counts_two_axial_steps_not_a_diagonal_too():
    corner = np.zeros((5, 5), dtype=bool)
    corner[1, 1] = corner[1, 2] = corner[2, 2] = True
    assert skeleton_length(corner, pixel_size=1.0) == pytest.approx(2 * KULPA_AXIAL)


@pytest.mark.parametrize("angle", np.radians([0, 10, 22.5, 30, 45, 60, 80]))
def test_digital_lines_at_any_angle_within_kulpa_bound(angle):
    length = 300.0
    steps = np.arange(0, length, 0.25)
    rows = np.round(200 + steps * np.sin(angle)).astype(int)
    cols = np.round(5 + steps * np.cos(angle)).astype(int)
    lines = np.zeros((520, 520), dtype=bool)
    lines[rows, cols] = True
    from skimage.morphology import skeletonize

    measured = skeleton_length(skeletonize(lines), pixel_size=1.0)
    assert abs(measured / length - 1) < 1 - KULPA_AXIAL + 1 / length


def test_area_fraction():
    cracks = np.zeros((10, 20), dtype=bool)
    cracks[:, :3] = True
    assert crack_area_fraction(cracks) == pytest.approx(0.15)


def test_region_density_weights_by_the_frames_that_hold_a_region():
    lines = np.zeros((100, 200), dtype=bool)
    lines[20, 20:61] = lines[60, 20:61] = lines[20:61, 20] = lines[20:61, 60] = True
    regions = measure_regions(lines, pixel_size=1e-3, min_area=1)
    assert regions.count == 1
    width, height = regions.bbox_width[0], regions.bbox_height[0]
    expected = 1 / ((0.2 - width) * (0.1 - height))
    assert region_density(regions, image_shape=lines.shape) == pytest.approx(expected)
    empty = measure_regions(np.zeros((10, 10), dtype=bool), pixel_size=1e-3, min_area=1)
    assert region_density(empty, image_shape=(10, 10)) == 0.0
    # a face covering half the image: half the frames
    half = region_density(regions, image_shape=lines.shape, face_share=0.5)
    assert half == pytest.approx(2 * expected)
