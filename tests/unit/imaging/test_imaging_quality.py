"""The network's quality: each measure out of a crack network's range is an issue."""

import numpy as np
import pytest

from beamparticle.imaging.quality import (
    MAX_CRACK_AREA_FRACTION,
    MAX_LINE_FRACTION,
    MAX_NEAR_MINIMUM,
    MIN_BOUNDARY_SHARE,
    MIN_SEGMENT_OVER_RADIUS,
    NEAR_MINIMUM,
    TEXTURE_CELL_FACTOR,
    network_quality,
)

MIN_RADIUS = 2.8e-4  # m
RADII = np.linspace(1.5e-3, 3.5e-3, 40)  # cells of 1.5-3.5 mm: far above the minimum


def quality(**changes):
    measures = {
        "crack_area_fraction": 0.05,
        "line_fraction": 0.12,
        "ends": 2,
        "junctions": 40,
        "face_area": 1e-3,
        "boundary_share": 0.98,
        "skeleton_length": 0.15,  # 61 segments of 2.5 mm
        "radii": RADII,
        "min_radius": MIN_RADIUS,
        "fragment_extents": np.full(10, 1e-3),
    }
    return network_quality(**{**measures, **changes})


def test_a_closed_network_raises_no_issue():
    good = quality()
    assert good.issues == () and good.trustworthy and good.warnings == ()
    assert good.dangling_end_density == pytest.approx(2e3)
    assert good.ends_per_junction == pytest.approx(0.05)
    assert good.mean_segment_length == pytest.approx(0.15 / 61)
    assert good.near_minimum_share == 0.0
    assert good.fragments_removed == 10 and good.texture_scale == pytest.approx(1e-3)


piled = np.concatenate([np.full(9, 1.2 * MIN_RADIUS), np.full(31, 2e-3)])


@pytest.mark.parametrize(
    ("changes", "code", "needle"),
    [
        ({"crack_area_fraction": MAX_CRACK_AREA_FRACTION + 0.01}, "crack_area", "crack area"),
        ({"line_fraction": MAX_LINE_FRACTION + 0.01}, "flooded", "line mask covers"),
        ({"ends": 50, "junctions": 40}, "fragments", "dangling crack ends"),
        ({"boundary_share": MIN_BOUNDARY_SHARE - 0.01}, "open_lines", "bound a region"),
        ({"radii": piled}, "radii_at_minimum", "pile against the cut"),
        (
            {"skeleton_length": 0.9 * MIN_SEGMENT_OVER_RADIUS * RADII.mean() * 61},
            "short_segments",
            "average",
        ),
        (
            {"fragment_extents": np.full(41, 1.1 * RADII.mean())},
            "texture_sized_cells",
            "texture's size",
        ),
    ],
)
def test_each_implausible_measure_is_an_issue(changes, code, needle):
    result = quality(**changes)
    assert [issue.code for issue in result.issues] == [code]
    assert needle in result.warnings[0] and not result.trustworthy
    assert ": " in result.warnings[0]  # what is wrong, then what to change


def test_the_thresholds_hold_at_their_edges():
    share = MAX_NEAR_MINIMUM  # exactly at the limit: no issue
    count = round(share * 40)
    radii = np.concatenate([np.full(count, NEAR_MINIMUM * MIN_RADIUS), np.full(40 - count, 2e-3)])
    assert quality(radii=radii).near_minimum_share == pytest.approx(share)
    assert quality(radii=radii).trustworthy
    # fragments smaller than the cells, or fewer than them, say nothing of the cells
    assert quality(fragment_extents=np.full(41, RADII.mean() / TEXTURE_CELL_FACTOR)).trustworthy
    assert quality(fragment_extents=np.full(39, RADII.mean())).trustworthy


def test_no_region_no_issue():
    """An image without a crack network is not a segmentation failure."""
    empty = quality(crack_area_fraction=0.5, line_fraction=0.9, radii=np.empty(0))
    assert empty.issues == () and empty.trustworthy
    assert quality(ends=3, junctions=0).ends_per_junction == float("inf")
    assert quality(ends=0, junctions=0).ends_per_junction == 0.0
    assert quality(fragment_extents=np.empty(0)).texture_scale is None
