"""Symmetries: the statistics do not depend on the image's orientation, and scale with
the pixel size.

The grey-level thresholds, cleaning and the disk closing commute exactly with 90°
rotations and mirrors (their footprints are symmetric), so Otsu's crack pixels are the
same. The ridge filter's background is smoothed on blocks anchored at the image's top
left corner, which a rotation moves: its crack pixels may differ at a few pixels.
Thinning (Zhang-Suen works by directional sub-iterations) and the walks along the
skeleton (ties broken in a fixed order of the neighbours) may place a crack's centre
line differently, by at most a pixel, which bounds the per-region change. A change of
pixel size with sizes in pixels changes nothing but the unit: results scale exactly.
"""

import numpy as np
import pytest

from beamparticle.imaging import AnalysisOptions, Otsu, Pixels, Ridges, analyze_cracks
from beamparticle.imaging.pipeline import SIZES
from beamparticle.imaging.synthetic import draw_tessellation, voronoi_tessellation

PIXEL = 50e-6


@pytest.fixture(scope="module")
def image():
    rng = np.random.default_rng(21)
    tessellation = voronoi_tessellation((0.0, 0.0, 0.05, 0.04), min_distance=3e-3, rng=rng)
    drawn = draw_tessellation(
        tessellation, pixel_size=PIXEL, gap_fraction=0.3, blur=Pixels(1), noise=0.05, rng=rng
    )
    return drawn.image


@pytest.fixture(scope="module", params=[Otsu(), Ridges()], ids=["otsu", "ridges"])
def method(request):
    return request.param


@pytest.fixture(scope="module")
def reference(image, method):
    return analyze_cracks(
        image, AnalysisOptions(pixel_size=PIXEL, threshold=method, ks_samples=99)
    )


def _rotate_back(x, y, width, height):
    """Coordinates in the original image of a point of np.rot90(image) (90° anticlockwise)."""
    return y, height - x


def _mirror_back(x, y, width, height):
    """Coordinates in the original image of a point of np.fliplr(image)."""
    return width - x, y


@pytest.mark.parametrize(
    ("transform", "back"),
    [(np.rot90, _rotate_back), (np.fliplr, _mirror_back)],
    ids=["rotation-90", "mirror"],
)
def test_statistics_invariant_to_rotation_and_mirror(image, method, reference, transform, back):
    options = AnalysisOptions(pixel_size=PIXEL, threshold=method, ks_samples=99)
    result = analyze_cracks(transform(image), options)
    assert result.regions.count == reference.regions.count
    if isinstance(method, Otsu):
        assert result.crack_area_fraction == reference.crack_area_fraction  # exact
    else:
        # measured 1.5e-5 (rotation) and 1.6e-4 (mirror) of the crack pixels
        change = abs(result.crack_area_fraction / reference.crack_area_fraction - 1)
        assert change < 1e-3

    # match each region to the reference region under its centroid
    rows, cols = image.shape
    x, y = back(result.regions.centroid_x, result.regions.centroid_y, cols * PIXEL, rows * PIXEL)
    col = np.floor(x / PIXEL).astype(int)
    row = np.floor(rows - y / PIXEL).astype(int)
    matched = reference.regions.labels[row, col] - 1
    assert np.all(matched >= 0) and np.unique(matched).size == matched.size
    radius = result.regions.equivalent_radius
    reference_radius = reference.regions.equivalent_radius[matched]
    # a centre line moved by up to one pixel changes the area by up to perimeter x pixel,
    # the equivalent radius by about a pixel
    assert np.all(np.abs(radius - reference_radius) <= PIXEL)
    area_change = np.abs(result.regions.area - reference.regions.area[matched])
    assert np.all(area_change <= reference.regions.perimeter[matched] * PIXEL)

    fit, fit0 = result.weibull, reference.weibull
    shape_half_width = (fit0.shape_interval[1] - fit0.shape_interval[0]) / 2
    assert abs(fit.shape - fit0.shape) < shape_half_width / 4
    assert abs(fit.scale - fit0.scale) < PIXEL
    # thinning may resolve each junction differently, by about a pixel of line; a
    # crack network has about two junctions per cell (Euler: a trivalent network)
    cells = reference.regions.count + reference.regions.n_border
    length_change = abs(result.crack_length_density - reference.crack_length_density)
    assert length_change * reference.image_area <= 2 * cells * PIXEL


def scaled_options(pixel, method, *, metres):
    """The default options at PIXEL with every size fixed in pixels, at `pixel` per pixel.

    Sizes are :class:`Pixels`, or metres scaled with the pixel if `metres`.
    """
    default = AnalysisOptions(pixel_size=PIXEL, threshold=method)

    def size(px, power=1):
        return px * pixel**power if metres else Pixels(px)

    if isinstance(method, Ridges):
        method = Ridges(
            background_scale=size(method.background_scale / PIXEL),
            texture_window=size(method.texture_window / PIXEL),
        )
    return AnalysisOptions(
        pixel_size=pixel,
        crack_width=tuple(size(w / PIXEL) for w in default.crack_width),
        threshold=method,
        ks_samples=99 if not metres else 0,
        **{name: size(default.pixels(name, power=power), power) for name, power in SIZES},
    )


@pytest.mark.parametrize("factor", [2.0, 0.1])
def test_results_scale_with_pixel_size(image, method, reference, factor):
    result = analyze_cracks(image, scaled_options(PIXEL * factor, method, metres=False))
    regions, regions0 = result.regions, reference.regions
    np.testing.assert_array_equal(regions.labels, regions0.labels)
    np.testing.assert_allclose(regions.area, regions0.area * factor**2, rtol=1e-12)
    np.testing.assert_allclose(regions.equivalent_radius, regions0.equivalent_radius * factor)
    np.testing.assert_allclose(regions.perimeter, regions0.perimeter * factor, rtol=1e-12)
    np.testing.assert_allclose(regions.centroid_x, regions0.centroid_x * factor, rtol=1e-12)
    np.testing.assert_allclose(regions.centroid_y, regions0.centroid_y * factor, rtol=1e-12)
    assert result.crack_area_fraction == reference.crack_area_fraction
    assert result.crack_length_density == pytest.approx(
        reference.crack_length_density / factor, rel=1e-12
    )
    assert result.region_density == pytest.approx(reference.region_density / factor**2, rel=1e-12)
    # the maximum-likelihood optimiser stops at a relative tolerance of about 1e-4
    fit, fit0 = result.weibull, reference.weibull
    assert fit.shape == pytest.approx(fit0.shape, rel=1e-4)
    assert fit.scale == pytest.approx(fit0.scale * factor, rel=1e-4)
    assert fit.ks_statistic == pytest.approx(fit0.ks_statistic, rel=1e-4)
    assert fit.ks_pvalue == pytest.approx(fit0.ks_pvalue, abs=2 / (fit.ks_samples + 1))


def test_sizes_in_metres_scale_with_the_pixel_size(image, method):
    """Options given in metres, scaled with the pixel, give the same pixel analysis."""

    def options(pixel):
        return scaled_options(pixel, method, metres=True)

    small = analyze_cracks(image, options(PIXEL))
    large = analyze_cracks(image, options(4 * PIXEL))
    np.testing.assert_array_equal(small.regions.labels, large.regions.labels)
    np.testing.assert_allclose(large.regions.area, small.regions.area * 16, rtol=1e-12)
