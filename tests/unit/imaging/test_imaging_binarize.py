"""Binarisation strategies: ridges, Otsu, Sauvola, inversion, images without cracks."""

import numpy as np
import pytest
from skimage.filters import threshold_sauvola

from beamparticle.errors import InputError
from beamparticle.imaging import Otsu, Pixels, Ridges, Sauvola
from beamparticle.imaging.binarize import crack_mask
from beamparticle.imaging.ridges import (
    LINE_RESPONSE,
    MIN_SCALE_PX,
    NOISE_RESPONSE,
    TEXTURE_RATIO,
    crack_scales,
    noise_level,
    ridge_strength,
)

THIN = (5e-5, 2e-4)  # the crack widths of the tests written for thin cracks (m)


def two_levels(rng, *, noise=0.02):
    grey = np.full((60, 80), 0.8)
    grey[20:23, :] = 0.2
    grey[:, 40:42] = 0.2
    return np.clip(grey + rng.normal(0, noise, grey.shape), 0, 1), grey < 0.5


def test_otsu_threshold_is_halfway_between_separate_levels(rng):
    grey, _ = two_levels(rng, noise=0.0)
    assert Otsu.threshold(grey) == pytest.approx(0.5, abs=0.01)
    blurred = np.linspace(0.2, 0.8, 61)
    assert Otsu.threshold(np.tile(blurred, (10, 1))) == pytest.approx(0.5, abs=0.01)


def test_otsu_finds_the_dark_cracks(rng):
    grey, truth = two_levels(rng)
    np.testing.assert_array_equal(crack_mask(grey, method=Otsu(), pixel_size=1e-4), truth)


def test_invert_finds_light_cracks(rng):
    grey, truth = two_levels(rng)
    mask = crack_mask(1 - grey, method=Otsu(), pixel_size=1e-4, invert=True)
    np.testing.assert_array_equal(mask, truth)
    assert not crack_mask(1 - grey, method=Otsu(), pixel_size=1e-4)[truth].any()


@pytest.mark.parametrize("noise", [0.0, 0.03])
def test_otsu_sees_no_crack_on_a_plain_surface(rng, noise):
    grey = np.clip(0.7 + rng.normal(0, noise, (50, 50)), 0, 1)
    assert not crack_mask(grey, method=Otsu(), pixel_size=1e-4).any()


def test_sauvola_threshold_equals_scikit_image(rng):
    grey = rng.random((70, 90)) * 0.6 + 0.2
    method = Sauvola(window=Pixels(15), k=0.3)
    ours = method.threshold(grey, pixel_size=1e-4)
    np.testing.assert_allclose(
        ours, threshold_sauvola(grey, window_size=15, k=0.3, r=0.5), atol=1e-4
    )


def test_sauvola_window_in_metres_is_an_odd_pixel_count():
    assert Sauvola(window=2.5e-3).window_pixels(50e-6) == 51
    assert Sauvola(window=2.4e-3).window_pixels(50e-6) == 49
    assert Sauvola(window=Pixels(1)).window_pixels(50e-6) == 3


def test_sauvola_handles_uneven_light(rng):
    grey, truth = two_levels(rng, noise=0.01)
    light = np.linspace(1.0, 0.35, grey.shape[1])[None, :]
    dim = grey * light
    sauvola = crack_mask(dim, method=Sauvola(window=Pixels(21)), pixel_size=1e-4)
    otsu = crack_mask(dim, method=Otsu(), pixel_size=1e-4)
    assert np.mean(sauvola == truth) > 0.99
    assert np.mean(otsu == truth) < 0.9  # the dim side of the surface reads as crack


def test_sauvola_window_larger_than_the_image():
    with pytest.raises(InputError, match="sauvola_window: expected a window smaller"):
        Sauvola(window=Pixels(101)).check((60, 100), pixel_size=1e-4)


@pytest.mark.parametrize(
    ("make", "key"),
    [
        (lambda: Sauvola(k=0), "sauvola_k"),
        (lambda: Sauvola(dynamic_range=-1), "sauvola_dynamic_range"),
        (lambda: Otsu(min_contrast=1.5), "min_contrast"),
    ],
)
def test_bad_parameters(make, key):
    with pytest.raises(InputError, match=key):
        make()


def test_otsu_threshold_is_scikit_image_when_the_optimum_is_unique(rng):
    from skimage.filters import threshold_otsu

    grey = np.clip(rng.normal(0.6, 0.1, (200, 200)), 0, 1)
    grey[::20] = 0.2
    bin_width = (grey.max() - grey.min()) / 256
    assert abs(Otsu.threshold(grey) - threshold_otsu(grey)) <= bin_width / 2 + 1e-12


# ---- the ridge filter --------------------------------------------------------------


def gaussian_line(sigma, *, depth=0.5, shape=(40, 200)):
    """A vertical dark line of Gaussian profile (standard deviation `sigma` px)."""
    x = np.arange(shape[1]) - shape[1] // 2
    return np.tile(1 - depth * np.exp(-(x**2) / (2 * sigma**2)), (shape[0], 1))


@pytest.mark.parametrize("sigma", [0.75, 1.0, 1.4])
def test_ridge_strength_of_a_line_is_its_depth_times_the_line_response(sigma):
    """Lines whose best scale (σ √2) is within the default range: within 98 % of theory."""
    strength = ridge_strength(gaussian_line(sigma), crack_scales(THIN, 50e-6))
    response = strength[20, 100] / 0.5
    assert 0.98 * LINE_RESPONSE < response < 1.01 * LINE_RESPONSE
    assert strength[20, 100] == strength[20].max()  # the line's middle


@pytest.mark.parametrize("crack_width", [(5e-5, 2e-4), (2e-4, 3e-4), (5e-5, 5e-4)])
def test_noise_response_is_the_measured_percentile(crack_width):
    scales = crack_scales(crack_width, 50e-6)
    noise = np.random.default_rng(3).standard_normal((1000, 1000)).astype(np.float32)
    strength = ridge_strength(noise, scales)
    expected = NOISE_RESPONSE / min(scales)
    assert np.quantile(strength, 0.999) == pytest.approx(expected, rel=0.03)


def test_noise_level_is_found_under_cracks_and_shading(rng):
    clean = np.linspace(0.5, 0.9, 300)[None, :] * np.ones((300, 1))
    clean[::25, :] = 0.2  # cracks, 4 % of the pixels
    noisy = clean + rng.normal(0, 0.03, clean.shape)
    assert noise_level(noisy) == pytest.approx(0.03, rel=0.05)
    assert noise_level(clean) < 0.002


def test_scales_follow_the_pixel_size_in_steps_of_at_most_root_two():
    assert crack_scales(THIN, 50e-6) == pytest.approx((1.2335, 1.7024), rel=1e-3)
    wide = crack_scales((5e-5, 1e-3), 50e-6)
    assert wide[0] > MIN_SCALE_PX and wide[-1] < 10.0
    assert np.all(np.diff(np.log2(wide)) <= 0.5 + 1e-9)
    # below the optics' blur the range is 1.05 to 2 px, whatever the pixel size
    assert crack_scales(THIN, 100e-6) == crack_scales(THIN, 200e-6)


def test_background_is_the_surface_without_its_cracks():
    light = np.linspace(1.0, 0.5, 400)[None, :] * np.ones((300, 1))
    grey = light.copy()
    grey[:, 100:102] *= 0.3
    grey[150:152, :] *= 0.3
    background = Ridges().background(grey, pixel_size=50e-6, crack_width=THIN)
    np.testing.assert_allclose(background[50:250, 50:350], light[50:250, 50:350], rtol=0.02)


def test_hysteresis_keeps_a_faint_stretch_of_a_strong_crack_only():
    grey = np.full((120, 200), 0.8)
    grey[30, 10:190] = 0.2  # strong, then faint from column 100
    # a faint line: stronger than the low threshold, weaker than the high one
    grey[30, 100:190] = 0.8 * (1 - 0.15)
    grey[90, 100:190] = 0.8 * (1 - 0.15)  # the same faint line alone
    lines = crack_mask(grey, method=Ridges(), pixel_size=50e-6, crack_width=THIN)
    assert lines[30, 10:185].all()
    assert not lines[85:95].any()


def test_ridges_see_no_crack_in_light_falloff_and_mottling(rng):
    from scipy.ndimage import gaussian_filter

    rows, cols = np.mgrid[0:300, 0:300]
    light = 1 - 0.35 * ((rows - 150) ** 2 + (cols - 150) ** 2) / (2 * 150**2)
    mottling = 1 + 0.1 * gaussian_filter(rng.standard_normal((300, 300)), 20) * 20
    grey = np.clip(0.8 * light * mottling + rng.normal(0, 0.02, (300, 300)), 0, 1)
    assert not crack_mask(grey, method=Ridges(), pixel_size=50e-6).any()


def test_crack_pixels_are_the_line_at_half_depth():
    from scipy.ndimage import gaussian_filter1d

    grey = np.full((60, 80), 0.8)
    grey[:, 39:42] = 0.2  # three pixels wide, blurred by the optics
    grey = gaussian_filter1d(grey, 1.0, axis=1)
    found = Ridges().segment(grey, pixel_size=50e-6, crack_width=THIN)
    lines, cracks = found.lines, found.cracks
    assert np.all(lines[cracks])
    half_depth = grey <= (0.8 + grey.min()) / 2
    np.testing.assert_array_equal(cracks, half_depth)
    assert np.all(half_depth.sum(axis=1) == 3)


@pytest.mark.parametrize(
    ("make", "key"),
    [
        (lambda: Ridges(low_contrast=0.3, high_contrast=0.2), "low_contrast"),
        (lambda: Ridges(low_contrast=0.0), "low_contrast"),
        (lambda: crack_scales((2e-4, 1e-4), 5e-5), "crack_width"),
        (
            lambda: Ridges().check((100, 100), pixel_size=5e-5, crack_width=(1e-4, 0.05)),
            "crack_width",
        ),
        (
            lambda: Ridges(texture_window=0.0).check(
                (100, 100), pixel_size=5e-5, crack_width=THIN
            ),
            "texture_window",
        ),
    ],
)
def test_bad_ridge_parameters(make, key):
    with pytest.raises(InputError, match=key):
        make()


@pytest.mark.parametrize("crack_width", [(5e-5, 5e-4), (1.25e-4, 3.5e-4)])
def test_texture_ratio_is_the_measured_percentile_over_the_median(crack_width):
    """A random field exceeds TEXTURE_RATIO times its median response at 0.1 % of pixels."""
    noise = np.random.default_rng(4).standard_normal((1000, 1000)).astype(np.float32)
    strength = ridge_strength(noise, crack_scales(crack_width, 50e-6))
    ratio = np.quantile(strength, 0.999) / np.median(strength)
    assert ratio == pytest.approx(TEXTURE_RATIO, rel=0.03)


def textured_surface_with_a_crack(rng, *, texture):
    """Grain-sized dark and light spots (relative depth `texture`) and one crack of depth 0.6."""
    from scipy.ndimage import gaussian_filter

    grains = gaussian_filter(rng.standard_normal((400, 400)), 2.0)
    grey = 0.7 * (1 + texture * grains / grains.std())
    grey[:, 200:203] *= 0.4
    return np.clip(grey, 0, 1)


def test_the_texture_floor_keeps_the_crack_and_drops_the_texture(rng):
    grey = textured_surface_with_a_crack(rng, texture=0.12)
    above = crack_mask(grey, method=Ridges(), pixel_size=50e-6)
    plain = crack_mask(grey, method=Ridges(above_texture=False), pixel_size=50e-6)
    off_crack = np.ones(grey.shape, dtype=bool)
    off_crack[:, 190:213] = False
    assert above[20:380, 201].all() and plain[20:380, 201].all()
    # the texture's 0.1 % outliers start lines, grown by the hysteresis: about 1 %
    assert above[off_crack].mean() < 0.015
    assert plain[off_crack].mean() > 0.3  # without the floor the grains are lines too


def test_dark_pixels_are_darker_than_the_surface_median_by_the_high_contrast():
    grey = np.full((200, 200), 0.8)
    grey[50:60, 50:60] = 0.8 * 0.75  # a void: 25 % darker
    grey[120:130, 120:130] = 0.8 * 0.85  # a stain: 15 % darker
    dark = Ridges().segment(grey, pixel_size=50e-6, crack_width=THIN).dark
    assert dark[50:60, 50:60].all()
    assert not dark[120:130, 120:130].any()
    assert dark.sum() == 100


@pytest.mark.parametrize("sigma_line", [4.5, 9.0])
@pytest.mark.parametrize("offset", [0.0, 1.5, 2.5, 3.5])
def test_the_reduced_scales_see_a_wide_line_as_the_full_image_does(sigma_line, offset):
    """Scales from 2 PYRAMID_SCALE_PX on are filtered on a reduced image: within 3.5 %."""
    from skimage.filters import sato

    from beamparticle.imaging.ridges import PYRAMID_SCALE_PX

    sigma = sigma_line * np.sqrt(2)  # the line's best scale
    assert sigma >= 2 * PYRAMID_SCALE_PX
    x = np.arange(240) - 120 - offset  # the line's middle anywhere on the blocks
    line = np.tile(1 - 0.5 * np.exp(-(x**2) / (2 * sigma_line**2)), (64, 1)).astype(np.float32)
    reduced = ridge_strength(line, (sigma,))[32]
    full = sato(line, sigmas=[sigma], black_ridges=True, mode="mirror")[32]
    assert reduced.max() == pytest.approx(full.max(), rel=0.035)
    assert abs(np.argmax(reduced) - np.argmax(full)) <= 1  # on the line's middle


def test_enlarge_is_bilinear_zoom_by_blocks(rng):
    from scipy import ndimage

    from beamparticle.imaging.ridges import enlarge

    coarse = rng.random((17, 23)).astype(np.float32)
    expected = ndimage.zoom(coarse, 4, order=1, mode="grid-mirror", grid_mode=True)
    np.testing.assert_allclose(enlarge(coarse, 4, (65, 90)), expected[:65, :90], atol=1e-6)
