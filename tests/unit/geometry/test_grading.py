"""Graded coordinate lists: the two grading laws, breakpoints, mirroring."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from beamparticle.geometry.grading import _SAMPLES as SAMPLES
from beamparticle.geometry.grading import (
    coordinates_from_sizes,
    distinct_breakpoints,
    geometric_sizes,
    graded_lines,
    linear_size,
    mirrored,
)


@given(
    length=st.floats(0.01, 1.0),
    first=st.floats(1e-5, 1e-3),
    largest=st.floats(1e-3, 1e-2),
    growth=st.floats(1.01, 2.0),
)
def test_geometric_sizes_fill_the_length_and_grow_by_at_most_the_ratio(
    length, first, largest, growth
):
    sizes = geometric_sizes(length, first=first, largest=largest, growth=growth)
    assert sizes.sum() == pytest.approx(length, rel=1e-12)
    ratios = sizes[1:] / sizes[:-1]
    assert np.all(ratios <= growth * (1 + 1e-12)) and np.all(ratios >= 1 - 1e-12)
    # scaled down by at most one element's worth of the length
    assert sizes.max() <= largest * (1 + 1e-12)
    assert sizes[0] >= first * (1 - sizes.max() / length) * (1 - 1e-12)
    coordinates = coordinates_from_sizes(sizes, length)
    assert coordinates[0] == 0.0 and coordinates[-1] == length
    assert np.all(np.diff(coordinates) > 0)


def test_linear_size_is_fine_in_the_zones_and_grows_to_coarse():
    x = np.array([0.5, 0.55, 0.6, 0.7, 1.0, 5.0])
    size = linear_size(x, [0.5], fine=0.002, coarse=0.01, refined_width=0.1, growth=0.1)
    np.testing.assert_allclose(size, [0.002, 0.002, 0.007, 0.01, 0.01, 0.01])
    two_zones = linear_size(x, [0.5, 1.0], fine=0.002, coarse=0.01, refined_width=0.1, growth=0.1)
    assert two_zones[4] == 0.002


def test_graded_lines_keep_breakpoints_and_merge_round_off_duplicates():
    marks = [0.0, 0.3, 0.3 + 1e-17, 1.0]
    x = graded_lines(marks, lambda s: np.full_like(s, 0.1))
    assert np.sum(np.isclose(x, 0.3)) == 1
    assert x[0] == 0.0 and x[-1] == 1.0
    assert np.diff(x).min() > 0.05
    assert distinct_breakpoints([1.0, 0.0, 0.5, 0.5 + 1e-12]).tolist() == [0.0, 0.5, 1.0]


@given(
    breakpoints=st.lists(st.floats(0.0, 1.0), min_size=0, max_size=5),
    fine=st.floats(0.005, 0.05),
)
# a zone edge (0.6) inside a sample of the integral, two samples per fine piece: a
# spacing 1.2 % above the size at its ends, within the size one sample further
@example(breakpoints=[0.98828125, 0.0078125], fine=0.005)
def test_graded_lines_follow_the_size_and_pass_through_every_breakpoint(breakpoints, fine):
    def size(x):
        return linear_size(x, [0.5], fine=fine, coarse=0.1, refined_width=0.2, growth=0.5)

    x = graded_lines([0.0, 1.0, *breakpoints], size)
    # of breakpoints within round-off of each other the smallest is kept, the ends too
    assert x[0] == 0.0 and x[-1] == pytest.approx(1.0, abs=1e-9) and np.all(np.diff(x) > 0)
    for mark in distinct_breakpoints([0.0, 1.0, *breakpoints]):
        assert np.min(np.abs(x - mark)) == 0.0
    # no spacing larger than the size within one sample of the integral of its ends (the
    # number of pieces is rounded up; between samples the density is linear, within the
    # sizes at the samples); this size is V-shaped, its largest over a span at an end
    sample = 1.0 / (SAMPLES - 1)  # the longest interval is the whole [0, 1]
    spacing = np.diff(x)
    largest = np.maximum(size(x[:-1] - sample), size(x[1:] + sample))
    assert np.all(spacing <= largest * (1 + 1e-6))
    # and within 1 % of the size at its ends where no zone edge is near
    smooth = np.minimum(np.abs(x[:-1] - 0.5), np.abs(x[1:] - 0.5))
    smooth = np.abs(smooth - 0.1) > 3 * sample  # the zone's edges: 0.5 -+ 0.1
    assert np.all(spacing[smooth] <= np.maximum(size(x[:-1]), size(x[1:]))[smooth] * (1 + 0.01))


def test_mirrored_lists_are_symmetric_node_for_node():
    upper = np.array([0.5, 0.6, 0.75, 1.0])
    whole = np.concatenate([mirrored(upper, 1.0), upper[1:]])
    assert whole[0] == 0.0
    np.testing.assert_array_equal(whole, (1.0 - whole)[::-1])
