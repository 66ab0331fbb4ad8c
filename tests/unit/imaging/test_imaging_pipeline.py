"""The whole analysis on arrays: options, results, outputs."""

import json

import numpy as np
import pytest

from beamparticle.errors import InputError
from beamparticle.imaging import (
    AnalysisOptions,
    Bootstrap,
    Pixels,
    Sauvola,
    analyze_cracks,
    render_cracks,
)
from beamparticle.imaging.figures import FIGURES
from beamparticle.io import read_csv

PIXEL = 1e-4


@pytest.fixture
def grid():
    """A 4 x 3 mm grid of cracks, cells of 5 mm at 0.1 mm per pixel, sizes jittered."""
    xs = np.array([0.004, 0.0095, 0.0145, 0.0205, 0.025, 0.0305, 0.036])
    ys = np.array([0.003, 0.0085, 0.0135, 0.019, 0.0245, 0.027])
    segments = [[[x, 0.0], [x, 0.03]] for x in xs] + [[[0.0, y], [0.04, y]] for y in ys]
    image = render_cracks(
        np.array(segments),
        np.full(len(segments), 3 * PIXEL),
        pixel_size=PIXEL,
        extent=(0, 0, 0.04, 0.03),
    )
    cells = np.outer(np.diff(ys), np.diff(xs)).ravel()
    return image, cells


def test_grid_cells_are_measured(grid):
    image, cells = grid
    result = analyze_cracks(image, AnalysisOptions(pixel_size=PIXEL, ks_samples=19))
    assert result.regions.count == cells.size
    np.testing.assert_allclose(np.sort(result.regions.area), np.sort(cells), rtol=0.01)
    assert result.weibull is not None and result.message is None
    assert set(result.timings) == {
        "binarize", "clean", "close", "skeleton", "bridge", "regions", "measures", "statistics"
    }  # fmt: skip
    results = result.results()
    assert results["n_regions"] == cells.size
    assert results["weibull_shape_interval"][0] < results["weibull_shape"]
    assert results["image_pixels"] == [400, 300]  # width, height as image_size_m
    assert results["image_size_m"] == pytest.approx([0.04, 0.03])


def test_input_is_not_modified_and_colour_gives_the_same(grid):
    image, _ = grid
    copy = image.copy()
    grey = analyze_cracks(image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    np.testing.assert_array_equal(image, copy)
    colour = np.repeat((image * 255).round().astype(np.uint8)[..., None], 3, axis=2)
    from_colour = analyze_cracks(colour, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    np.testing.assert_allclose(from_colour.regions.area, grey.regions.area)


def test_invert_and_crop(grid):
    image, cells = grid
    light_cracks = 1.0 - image
    result = analyze_cracks(
        light_cracks, AnalysisOptions(pixel_size=PIXEL, invert=True, ks_samples=0)
    )
    assert result.regions.count == cells.size
    cropped = analyze_cracks(
        image, AnalysisOptions(pixel_size=PIXEL, crop=(0, 0, 200, 300), ks_samples=0)
    )
    assert cropped.grey.shape == (300, 200)
    assert cropped.regions.count < cells.size


def test_bootstrap_and_sauvola_options_are_recorded(grid):
    image, _ = grid
    options = AnalysisOptions(
        pixel_size=PIXEL,
        threshold=Sauvola(window=5e-3),
        intervals=Bootstrap(n_resamples=49),
        ks_samples=0,
    )
    described = options.describe()
    assert described["threshold"] == {
        "method": "sauvola", "window_px": 51, "window_m": pytest.approx(5.1e-3),
        "k": 0.2, "dynamic_range": 0.5,
    }  # fmt: skip
    assert described["intervals"] == {
        "method": "bootstrap",
        "n_resamples": 49,
        "kind": "percentile",
    }
    assert described["closing_radius_px"] == 3
    assert described["closing_radius_m"] == pytest.approx(3e-4)
    result = analyze_cracks(image, options, rng=np.random.default_rng(0))
    assert result.weibull.interval_method["method"] == "bootstrap"


def test_same_seed_same_result(grid):
    image, _ = grid
    options = AnalysisOptions(pixel_size=PIXEL, ks_samples=49)
    a = analyze_cracks(image, options, rng=np.random.default_rng(5)).results()
    b = analyze_cracks(image, options, rng=np.random.default_rng(5)).results()
    assert a == b


def test_no_crack_gives_zero_regions_and_a_message():
    plain = np.full((100, 120), 0.75)
    result = analyze_cracks(plain, AnalysisOptions(pixel_size=PIXEL))
    assert result.regions.count == 0 and result.weibull is None
    assert result.message.startswith("no crack found")
    results = result.results()
    assert results["n_regions"] == 0 and results["weibull_shape"] is None


def test_open_cracks_give_no_closed_region():
    image = render_cracks(
        np.array([[[0.002, 0.005], [0.008, 0.005]]]),
        [3e-4],
        pixel_size=PIXEL,
        extent=(0, 0, 0.01, 0.01),
    )
    result = analyze_cracks(image, AnalysisOptions(pixel_size=PIXEL))
    assert result.regions.count == 0
    assert result.message.startswith("no closed region found")


def test_too_few_or_equal_regions_no_fit():
    square = [
        [[0.003, 0.003], [0.007, 0.003]],
        [[0.007, 0.003], [0.007, 0.007]],
        [[0.007, 0.007], [0.003, 0.007]],
        [[0.003, 0.007], [0.003, 0.003]],
    ]
    image = render_cracks(
        np.array(square), np.full(4, 3e-4), pixel_size=PIXEL, extent=(0, 0, 0.01, 0.01)
    )
    result = analyze_cracks(image, AnalysisOptions(pixel_size=PIXEL))
    assert result.regions.count == 1 and result.weibull is None
    assert "too few for a Weibull fit" in result.message
    assert result.distribution is not None


@pytest.mark.parametrize(
    ("options", "key"),
    [
        ({"pixel_size": 0.0}, "pixel_size"),
        ({"pixel_size": -5e-5}, "pixel_size"),
        ({"pixel_size": float("nan")}, "pixel_size"),
        ({"confidence": 0.0}, "confidence"),
        ({"ks_samples": -2}, "ks_samples"),
        ({"ks_samples": 2.5}, "ks_samples"),
        ({"closing_radius": -1e-4}, "closing_radius"),
        ({"speck_area": Pixels(-1)}, "speck_area"),
        ({"min_region_area": float("inf")}, "min_region_area"),
    ],
)
def test_bad_options_name_the_key(options, key):
    with pytest.raises(InputError, match=f"^{key}: expected"):
        AnalysisOptions(**options)


def test_closing_radius_larger_than_the_image():
    with pytest.raises(InputError, match="closing_radius: expected a closing disk smaller"):
        analyze_cracks(np.full((40, 60), 0.5), AnalysisOptions(closing_radius=Pixels(20)))


def test_save_writes_tables_summary_and_figures(grid, tmp_path):
    image, cells = grid
    result = analyze_cracks(image, AnalysisOptions(pixel_size=PIXEL, ks_samples=19))
    written = result.save(tmp_path / "out", metadata={"image": "grid.png"})
    names = sorted(p.name for p in written)
    assert names == sorted(["regions.csv", "distribution.csv", "summary.json", *FIGURES])
    regions = read_csv(tmp_path / "out" / "regions.csv")
    np.testing.assert_allclose(regions["area_m2"], result.regions.area)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["image"] == "grid.png"
    assert summary["results"]["n_regions"] == cells.size
    assert summary["options"]["pixel_size_m"] == PIXEL
    assert summary["versions"]["numpy"] == np.__version__
    distribution = read_csv(tmp_path / "out" / "distribution.csv")
    assert np.all(np.diff(distribution["weibull_cdf"]) >= 0)


def test_save_without_regions(tmp_path):
    result = analyze_cracks(np.full((50, 50), 0.7), AnalysisOptions(pixel_size=PIXEL))
    result.save(tmp_path, figures=True)
    assert (tmp_path / "regions.csv").read_text().count("\n") == 1
    assert (tmp_path / "radius_histogram.png").stat().st_size > 0


def test_a_default_under_two_pixels_is_a_warning():
    from beamparticle.imaging import AnalysisOptions, Pixels

    assert AnalysisOptions(pixel_size=50e-6).small_defaults() == ()
    coarse = AnalysisOptions(pixel_size=5e-4)  # a wall photographed whole
    warned = "\n".join(coarse.small_defaults())
    assert "--spur-length 0.0003 m (the default) is 0.6 px" in warned
    assert "--speck-area" in warned and "e.g. --speck-area 4px2" in warned
    assert "--min-crack-length" not in warned  # 6 px: it works
    given = AnalysisOptions(pixel_size=5e-4, spur_length=Pixels(2), speck_area=Pixels(4))
    assert not any(w.startswith(("--spur-length", "--speck-area")) for w in given.small_defaults())
