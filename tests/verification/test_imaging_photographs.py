"""The default analysis on photograph-like images of known crack cells.

Truth: Voronoi cells of Poisson-disk seeds drawn with the look of a photograph of a
dried concrete face (:class:`PhotoLook`): cracks 70-150 µm wide (1.4-3 px at 50 µm),
interrupted in up to 30 % of the edges, a mottled texture at the millimetre scale, air
voids of 0.15-0.6 mm (dark round spots as dark as the cracks), a blur of one pixel,
the light falling to 65 % in the corners, sensor noise, JPEG for one image. Seeds
other than those the defaults were developed on.

The tolerances are the issue's: cell count within 10 %, mean equivalent radius within
5 %, Weibull shape within 15 %, crack length per unit area within 10 % (of the Weibull
law fitted to the true radii of the cells inside the image, and of the edges' length).
"""

import dataclasses

import numpy as np
import pytest
import shapely
import shapely.ops

from beamparticle.imaging import AnalysisOptions, Otsu, analyze_cracks, fit_weibull
from beamparticle.imaging.pattern import KULPA_AXIAL
from beamparticle.imaging.synthetic import (
    CrackCells,
    PhotoLook,
    draw_photograph,
    voronoi_tessellation,
)

PIXEL = 50e-6
LOOK = PhotoLook()

#: (seed, side in px, seed spacing of the cells in m, changes to the default look)
PHOTOGRAPHS = [
    pytest.param(101, 480, 1.0e-3, {"void_density": 2e4}, id="cells-1mm"),
    pytest.param(102, 560, 1.5e-3, {"gap_fraction": 0.2, "jpeg_quality": 80}, id="cells-1.5mm"),
    pytest.param(103, 640, 2.0e-3, {"void_density": 8e4}, id="cells-2mm-voids"),
    pytest.param(104, 720, 2.5e-3, {"texture_contrast": 0.15}, id="cells-2.5mm-texture"),
    pytest.param(105, 800, 3.0e-3, {"gap_fraction": 0.1, "noise": 0.03}, id="cells-3mm"),
    pytest.param(106, 880, 4.0e-3, {"texture_scale": 2e-3}, id="cells-4mm"),
]


def photograph(seed, side, spacing, changes, *, pixel=PIXEL):
    rng = np.random.default_rng(seed)
    length = side * PIXEL
    cells = voronoi_tessellation((0.0, 0.0, length, length), min_distance=spacing, rng=rng)
    look = dataclasses.replace(LOOK, **changes)
    return draw_photograph(cells, pixel_size=pixel, look=look, rng=rng)


def errors(result, cells):
    """Relative errors of the count, mean radius, Weibull shape and crack length."""
    true_radii = cells.equivalent_radii[cells.interior]
    radii = result.regions.equivalent_radius
    return {
        "count": result.regions.count / true_radii.size - 1,
        "radius": radii.mean() / true_radii.mean() - 1,
        "shape": result.weibull.shape / fit_weibull(true_radii, ks_samples=0).shape - 1,
        "length": result.crack_length_density / cells.crack_length_density - 1,
    }


TOLERANCE = {"count": 0.10, "radius": 0.05, "shape": 0.15, "length": 0.10}


@pytest.mark.parametrize(("seed", "side", "spacing", "changes"), PHOTOGRAPHS)
def test_defaults_recover_the_cells_of_photographs(seed, side, spacing, changes):
    drawn = photograph(seed, side, spacing, changes)
    result = analyze_cracks(drawn.image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    error = errors(result, drawn.cells)
    assert all(abs(error[k]) < TOLERANCE[k] for k in TOLERANCE), error
    assert result.warnings == ()


def test_the_otsu_threshold_fails_on_a_photograph():
    """The test has power: the former default misses the cells' sizes."""
    drawn = photograph(*PHOTOGRAPHS[5].values)
    options = AnalysisOptions(pixel_size=PIXEL, threshold=Otsu(), ks_samples=0)
    result = analyze_cracks(drawn.image, options)
    error = errors(result, drawn.cells)
    assert any(abs(error[k]) > TOLERANCE[k] for k in TOLERANCE), error


def test_the_same_surface_at_two_pixel_sizes_gives_the_same_statistics():
    """50 and 100 µm per pixel, one field of view: each within the tolerances."""
    seed, side, spacing, changes = 107, 800, 2.5e-3, {}
    results = {}
    for pixel in (PIXEL, 2 * PIXEL):
        drawn = photograph(seed, side, spacing, changes, pixel=pixel)
        result = analyze_cracks(drawn.image, AnalysisOptions(pixel_size=pixel, ks_samples=0))
        results[pixel] = errors(result, drawn.cells)
    for error in results.values():
        assert all(abs(error[k]) < TOLERANCE[k] for k in TOLERANCE), results


def _cells(polygons, extent):
    polygons = np.array(polygons)
    centres = shapely.get_coordinates(shapely.centroid(polygons))
    xmin, ymin, xmax, ymax = extent
    return CrackCells(
        polygons=polygons,
        seeds=centres,
        extent=extent,
        seed_density=len(polygons) / ((xmax - xmin) * (ymax - ymin)),
    )


EXTENT = (0.0, 0.0, 0.02, 0.015)  # 400 x 300 px


def test_voids_alone_give_no_crack():
    """Many voids (5 times the default density), some touching: no crack, no cell."""
    cells = _cells([shapely.box(*EXTENT)], EXTENT)
    look = dataclasses.replace(LOOK, void_density=2e5)
    drawn = draw_photograph(cells, pixel_size=PIXEL, look=look, rng=np.random.default_rng(8))
    assert len(drawn.voids) > 40
    result = analyze_cracks(drawn.image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    assert result.regions.count == 0
    assert result.message.startswith("no crack found")
    assert not result.skeleton.any() and result.crack_area_fraction == 0


@pytest.mark.parametrize(
    ("seed", "density", "diameters", "texture"),
    [(2, 1e5, (5e-4, 3e-3), 0.15), (4, 6e4, (1e-3, 4e-3), 0.1)],
    ids=["voids-0.5-3mm", "voids-1-4mm"],
)
def test_large_voids_on_a_textured_surface_close_no_cell(seed, density, diameters, texture):
    """Voids of millimetres, many touching, outlined by the ridge filter: no cell."""
    extent = (0.0, 0.0, 0.05, 0.04)  # 1000 x 800 px
    cells = _cells([shapely.box(*extent)], extent)
    look = dataclasses.replace(
        LOOK, void_density=density, void_diameter=diameters, texture_contrast=texture
    )
    drawn = draw_photograph(cells, pixel_size=PIXEL, look=look, rng=np.random.default_rng(seed))
    assert len(drawn.voids) > 100
    result = analyze_cracks(drawn.image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    assert result.regions.count == 0


@pytest.mark.parametrize(
    ("seed", "widths", "spacing"),
    [(2, (1e-3, 2e-3), 12e-3), (4, (1.5e-3, 3e-3), 14e-3)],
    ids=["cracks-1-2mm", "cracks-1.5-3mm"],
)
def test_cracks_wider_than_the_widest_expected_still_give_their_cells(seed, widths, spacing):
    """Mud-like cracks of 20 to 60 px (the default widest is 10 px): one centreline each."""
    rng = np.random.default_rng(seed)
    side = 1200 * PIXEL
    cells = voronoi_tessellation((0.0, 0.0, side, side), min_distance=spacing, rng=rng)
    look = dataclasses.replace(
        LOOK, crack_width=widths, gap_fraction=0.0, void_density=1e4, texture_contrast=0.12
    )
    drawn = draw_photograph(cells, pixel_size=PIXEL, look=look, rng=rng)
    result = analyze_cracks(drawn.image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    true_radii = cells.equivalent_radii[cells.interior]
    assert result.regions.count == true_radii.size
    assert abs(result.regions.equivalent_radius.mean() / true_radii.mean() - 1) < 0.05


@pytest.mark.parametrize("contrast", [0.1, 0.2])
def test_texture_alone_gives_no_cell(contrast):
    cells = _cells([shapely.box(*EXTENT)], EXTENT)
    look = dataclasses.replace(LOOK, void_density=0.0, texture_contrast=contrast)
    drawn = draw_photograph(cells, pixel_size=PIXEL, look=look, rng=np.random.default_rng(9))
    result = analyze_cracks(drawn.image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    assert result.regions.count == 0 and result.weibull is None


@pytest.mark.parametrize(
    "line", [((0.0, 0.0071), (0.02, 0.0071)), ((0.0, 0.003), (0.02, 0.012))], ids=["flat", "slant"]
)
def test_one_straight_crack_gives_no_cell_and_its_length(line):
    frame = shapely.box(*EXTENT)
    halves = shapely.get_parts(shapely.ops.split(frame, shapely.LineString(line)))
    cells = _cells(list(halves), EXTENT)
    look = dataclasses.replace(LOOK, gap_fraction=0.0)
    drawn = draw_photograph(cells, pixel_size=PIXEL, look=look, rng=np.random.default_rng(10))
    result = analyze_cracks(drawn.image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    assert result.regions.count == 0
    assert result.regions.n_border == 2  # the crack cuts the image in two
    assert result.message.startswith("no closed region")
    length = shapely.length(shapely.LineString(line))
    # Kulpa's weights are within 5.2 % for any one direction; the skeleton runs from
    # the centre of the first pixel to that of the last, one pixel short
    measured = result.crack_length_density * shapely.area(frame)
    assert abs(measured / length - 1) < 1 - KULPA_AXIAL + PIXEL / length
