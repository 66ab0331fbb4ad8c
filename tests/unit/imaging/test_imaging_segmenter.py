"""The trainable segmenter: labels, features, training with a held-out score, files."""

import numpy as np
import pytest
from skimage import io, util

from beamparticle.errors import InputError
from beamparticle.imaging import AnalysisOptions, Pixels, analyze_cracks, render_cracks
from beamparticle.imaging.segmenter import (
    PixelFeatures,
    Segmenter,
    Trained,
    read_labels,
    train_segmenter,
)

PIXEL = 1e-4


@pytest.fixture(scope="module")
def grid():
    """A grid of cracks on a mottled surface, and the crack pixels drawn."""
    rng = np.random.default_rng(5)
    lines = [[[x, 0.0], [x, 0.03]] for x in (0.006, 0.012, 0.018, 0.024)]
    lines += [[[0.0, y], [0.03, y]] for y in (0.006, 0.012, 0.018, 0.024)]
    drawn = render_cracks(lines, np.full(8, 3e-4), pixel_size=PIXEL, extent=(0, 0, 0.03, 0.03))
    truth = drawn < 0.5
    from scipy.ndimage import gaussian_filter

    mottling = gaussian_filter(rng.standard_normal(drawn.shape), 3)
    grey = np.clip(drawn * (0.8 + 0.6 * mottling) + rng.normal(0, 0.02, drawn.shape), 0, 1)
    return grey, truth


def labels_of(truth):
    from beamparticle.imaging.segmenter import Labels

    return Labels(crack=truth, surface=~truth)


@pytest.fixture(scope="module")
def trained(grid):
    grey, truth = grid
    return train_segmenter(
        [grey], [labels_of(truth)], pixel_size=PIXEL, trees=10, rng=np.random.default_rng(0)
    )


def test_the_features_are_per_pixel_and_at_scales_in_metres(grid):
    grey, _ = grid
    features = PixelFeatures(crack_width=(1e-4, 5e-4), sigma_min=1e-4, sigma_max=8e-4)
    values = features.compute(grey, pixel_size=PIXEL)
    assert values.shape[:2] == grey.shape and values.dtype == np.float32
    assert np.isfinite(values).all()
    # twice the pixel size: the same scales in m, half as many pixels
    assert features.scales_px(2 * PIXEL) == pytest.approx(np.array(features.scales_px(PIXEL)) / 2)


def test_a_segmenter_learns_the_cracks_and_is_scored_on_blocks_it_did_not_see(trained, grid):
    score = trained.score
    assert score.pixels > 0.1 * grid[0].size
    assert score.balanced_accuracy > 0.9 and score.crack_f1 > 0.8
    probability = trained.probability(grid[0], pixel_size=PIXEL)
    assert np.mean((probability >= 0.5) == grid[1]) > 0.97


def test_the_pipeline_with_a_segmenter_finds_the_cells(trained, grid):
    options = AnalysisOptions(pixel_size=PIXEL, threshold=Trained(trained), ks_samples=0)
    result = analyze_cracks(grid[0], options)
    assert result.regions.count == 9  # the 3 x 3 inner cells of the grid
    assert result.options.describe()["threshold"]["method"] == "segmenter"


def test_tiles_give_what_the_whole_image_gives(trained, grid, monkeypatch):
    import beamparticle.imaging.segmenter as module

    whole = trained.probability(grid[0], pixel_size=PIXEL)
    monkeypatch.setattr(module, "TILE", 97)  # tiles that cut the cracks anywhere
    np.testing.assert_allclose(trained.probability(grid[0], pixel_size=PIXEL), whole, atol=1e-6)


def test_a_segmenter_file_round_trips_and_other_files_are_refused(trained, grid, tmp_path):
    path = trained.save(tmp_path / "surface.segmenter")
    loaded = Segmenter.load(path)
    np.testing.assert_array_equal(
        loaded.probability(grid[0], pixel_size=PIXEL),
        trained.probability(grid[0], pixel_size=PIXEL),
    )
    assert not list(tmp_path.glob("*.partial"))
    other = tmp_path / "notes.txt"
    other.write_text("not a segmenter")
    with pytest.raises(InputError, match="expected a segmenter file"):
        Segmenter.load(other)
    with pytest.raises(InputError, match="expected a segmenter file"):
        Segmenter.load(tmp_path / "missing.segmenter")


def test_labels_black_crack_white_surface_grey_or_transparent_unlabelled(tmp_path):
    canvas = np.full((20, 30, 4), 128, dtype=np.uint8)
    canvas[..., 3] = 255
    canvas[5, :, :3] = 0  # a black stroke: crack
    canvas[12, :, :3] = 255  # a white stroke: not crack
    canvas[15, :, :3] = 0
    canvas[15, :, 3] = 0  # black but transparent: unlabelled
    path = tmp_path / "scribbles.png"
    io.imsave(path, canvas, check_contrast=False)
    labels = read_labels(path, shape=(20, 30))
    assert labels.crack[5].all() and labels.crack.sum() == 30
    assert labels.surface[12].all() and labels.surface.sum() == 30
    with pytest.raises(InputError, match="photograph's size"):
        read_labels(path, shape=(21, 30))
    grey = tmp_path / "white.png"
    io.imsave(grey, util.img_as_ubyte(np.ones((20, 30))), check_contrast=False)
    with pytest.raises(InputError, match="both classes"):
        read_labels(grey, shape=(20, 30))


def test_bad_training_options_are_refused(grid):
    grey, truth = grid
    with pytest.raises(InputError, match="held_out"):
        train_segmenter(
            [grey],
            [labels_of(truth)],
            pixel_size=PIXEL,
            held_out=1.0,
            rng=np.random.default_rng(0),
        )
    with pytest.raises(InputError, match="trees"):
        train_segmenter(
            [grey], [labels_of(truth)], pixel_size=PIXEL, trees=0, rng=np.random.default_rng(0)
        )


def test_sizes_in_pixels_are_refused_for_features():
    """Scales of a segmenter are in m, so that it applies at any pixel size."""
    assert PixelFeatures().sigma_min == pytest.approx(2.5e-5)
    assert not isinstance(PixelFeatures().sigma_max, Pixels)


def test_the_features_of_some_pixels_are_those_of_the_whole_image(grid, monkeypatch):
    import beamparticle.imaging.segmenter as module

    monkeypatch.setattr(module, "TILE", 113)
    features = PixelFeatures()
    where = np.random.default_rng(2).random(grid[0].shape) < 0.05
    whole = features.compute(grid[0], pixel_size=PIXEL)
    np.testing.assert_array_equal(
        features.compute(grid[0], pixel_size=PIXEL, where=where), whole[where]
    )
