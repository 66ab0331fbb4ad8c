"""Cracks of a lattice: broken facets joined end to end, counted against a grid by hand."""

import numpy as np
import pytest

from beamparticle.lattice.cracks import crack_labels, face_cracks
from beamparticle.lattice.tension import crack_geometry
from tests.fracture_helpers import square_grid_lattice

PITCH, NX, NY = 0.002, 12, 6


@pytest.fixture(scope="module")
def grid():
    return square_grid_lattice(NX, NY, PITCH)


def vertical_crack(lattice, column, rows):
    """The beams between cell columns `column - 1` and `column` in the given rows: a
    vertical crack along x = column * pitch."""
    x = lattice.positions[lattice.beam_cells, 0]
    y = lattice.positions[lattice.beam_cells, 1].mean(axis=1)
    line = column * PITCH
    crossing = (x.min(axis=1) < line) & (x.max(axis=1) > line)
    row = np.floor(y / PITCH).astype(int)
    return np.flatnonzero(crossing & np.isin(row, rows))


def test_cracks_from_the_faces_counted_by_hand(grid):
    bottom = [
        vertical_crack(grid, 2, [0]),
        vertical_crack(grid, 5, [0, 1]),
        vertical_crack(grid, 9, [0, 1, 2]),
    ]
    top = [vertical_crack(grid, 7, [NY - 1, NY - 2])]
    inner = [vertical_crack(grid, 4, [3])]  # touches no face
    broken = np.concatenate(bottom + top + inner)
    count, labels = crack_labels(grid, broken)
    assert count == 5
    # the facets of one crack share a label, those of different cracks do not
    sizes = np.bincount(labels)
    assert sorted(sizes) == [1, 1, 2, 2, 3]
    table = face_cracks(grid, broken, np.zeros(grid.n_dofs), faces=("bottom", "top"))
    bottom_rows = table.of_face("bottom")
    np.testing.assert_allclose(
        np.sort(table.position[bottom_rows]), [2 * PITCH, 5 * PITCH, 9 * PITCH]
    )
    np.testing.assert_allclose(np.sort(table.depth[bottom_rows]), [PITCH, 2 * PITCH, 3 * PITCH])
    summary = table.summary(("bottom", "top"))
    assert summary["drying_cracks_bottom_count"] == 3
    assert summary["drying_cracks_top_count"] == 1
    assert summary["drying_cracks_bottom_mean_spacing_m"] == pytest.approx(3.5 * PITCH)
    assert summary["drying_cracks_bottom_max_depth_m"] == pytest.approx(3 * PITCH)
    assert summary["drying_cracks_top_mean_depth_m"] == pytest.approx(2 * PITCH)


def test_the_opening_of_a_crack_under_free_shrinkage(grid):
    broken = vertical_crack(grid, 5, [0, 1])
    # a free contraction does not open a crack: the cells shrink with the material
    strain = -4e-4
    u = np.zeros(grid.n_dofs)
    u[0::3] = strain * grid.positions[:, 0]
    u[1::3] = strain * grid.positions[:, 1]
    table = face_cracks(grid, broken, u, faces=("bottom",), beam_eigenstrain=strain)
    assert table.mean_opening[0] == pytest.approx(0.0, abs=1e-15)
    # the cells held in place while the material shrinks: the crack opens by |eps| l
    held = face_cracks(
        grid, broken, np.zeros(grid.n_dofs), faces=("bottom",), beam_eigenstrain=strain
    )
    assert held.mean_opening[0] == pytest.approx(-strain * PITCH, rel=1e-9)


def horizontal_facet(lattice, column, row):
    """The beam between the cells of `column` in rows `row` and `row + 1`: the facet
    along y = (row + 1) * pitch from x = column * pitch to (column + 1) * pitch."""
    cells = lattice.beam_cells
    x = lattice.positions[cells, 0].mean(axis=1)
    y = lattice.positions[cells, 1]
    column_of = np.floor(x / PITCH).astype(int)
    line = (row + 1) * PITCH
    crossing = (y.min(axis=1) < line) & (y.max(axis=1) > line)
    return np.flatnonzero(crossing & (column_of == column))


def test_the_geometry_of_straight_doubled_and_stepped_cracks(grid):
    """Counted by hand on the grid: a crack straight through the height, two of them, and
    one that steps sideways by a cell half way up (a facet along the pull, which adds
    to its area and not to its projection)."""
    height = NY * PITCH
    removed = np.zeros(grid.n_beams, dtype=bool)
    removed[vertical_crack(grid, 4, range(NY))] = True
    one = crack_geometry(grid, removed, height)
    assert (one.facets_over_section, one.projected_over_section, one.tortuosity) == (
        pytest.approx(1.0, rel=1e-12),
        pytest.approx(1.0, rel=1e-12),
        pytest.approx(1.0, rel=1e-12),
    )
    removed[vertical_crack(grid, 8, range(NY))] = True
    two = crack_geometry(grid, removed, height)
    assert two.facets_over_section == pytest.approx(2.0, rel=1e-12)
    assert two.projected_over_section == pytest.approx(2.0, rel=1e-12)
    assert two.tortuosity == pytest.approx(1.0, rel=1e-12)
    stepped = np.zeros(grid.n_beams, dtype=bool)
    stepped[vertical_crack(grid, 4, [0, 1, 2])] = True
    step = horizontal_facet(grid, 4, 2)
    assert step.size == 1
    stepped[step] = True
    stepped[vertical_crack(grid, 5, [3, 4, 5])] = True
    geometry = crack_geometry(grid, stepped, height)
    assert geometry.facets_over_section == pytest.approx(7 / 6, rel=1e-12)
    assert geometry.projected_over_section == pytest.approx(1.0, rel=1e-12)
    assert geometry.tortuosity == pytest.approx(7 / 6, rel=1e-12)
