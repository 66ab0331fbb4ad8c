"""The ridge filter: how much each pixel looks like the middle of a dark line of crack width.

:class:`Ridges`, the default binarisation strategy (:mod:`~beamparticle.imaging.binarize`
holds the grey-level ones): the background (light, millimetre-scale mottling) is
divided out, a multiscale Sato filter measures the line strength at the crack widths,
and a hysteresis threshold keeps the lines that stand out of both the sensor noise and
the surface's own texture.

What tells a crack from texture is measured, not tuned per image:

- the *noise floor*: the response a white noise of the image's noise level
  (:func:`noise_level`) exceeds at 0.1 % of the pixels (:data:`NOISE_RESPONSE`);
- the *texture floor*: sand grains, paste mottling or paint grain are ridges too, but
  of a level that the median response over a few millimetres measures (cracks are a
  minority of the pixels). A random field whose multiscale response has that median
  exceeds :data:`TEXTURE_RATIO` times it at 0.1 % of its pixels: a crack must reach
  that somewhere, as a 0.1 % outlier of the texture would by chance (its fainter
  stretches are kept through the hysteresis, and the short fragments the texture
  still gives are removed by length in :mod:`~beamparticle.imaging.clean`).

Scales above :data:`PYRAMID_SCALE_PX` are filtered on the image reduced by powers of
two (the Sato response ``σ² λ`` does not depend on the sampling), so that cracks up to
tens of pixels wide cost little more than thin ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging.segmentation import Segmentation
from beamparticle.imaging.units import Size, describe_size, in_pixels

__all__ = [
    "BLURRED_LINE_PX",
    "LINE_RESPONSE",
    "MIN_SCALE_PX",
    "NOISE_RESPONSE",
    "PYRAMID_SCALE_PX",
    "TEXTURE_RATIO",
    "Ridges",
    "crack_scales",
    "enlarge",
    "noise_level",
    "reduce_by_blocks",
    "ridge_strength",
    "texture_level",
]

#: Sato response of a dark line of Gaussian profile and relative depth 1 at its own
#: scale: a line ``1 - exp(-x²/2s²)`` smoothed at ``σ`` has a curvature
#: ``s / (s² + σ²)^(3/2)`` at its centre; times ``σ²`` it peaks at ``σ = s √2``,
#: ``2 / (3 √3)``
LINE_RESPONSE = 2 / (3 * math.sqrt(3))
#: 99.9th percentile of the Sato response of a white Gaussian noise of unit standard
#: deviation, times the smallest scale (px): the Hessian of a noise smoothed at ``σ``
#: scales as ``1 / σ³``, times ``σ²``. Measured on 10⁶ pixels: 0.85 to 0.87 for
#: smallest scales of 1.05 to 3 px (a unit test checks it)
NOISE_RESPONSE = 0.87
#: 99.9th percentile over the median of the multiscale Sato response of a Gaussian
#: random field: 4.22-4.24 for the scale ranges of 1.2-4.3 px and 2.5-7 px, on 10⁶
#: pixels of white noise (a unit test checks it). The texture floor is this times the
#: local median response
TEXTURE_RATIO = 4.2
#: smallest scale of the ridge filter (px): scikit-image's Hessian uses an 8 sigma
#: kernel above 1 px and a 100 sigma one (12 times slower) at or below; finer scales
#: see nothing more in a photograph, whose optics blur by about a pixel
MIN_SCALE_PX = 1.05
#: largest scale of the ridge filter at least (px): a line blurred by the optics
#: (sigma of 1 to 2 px) is that wide however thin the crack
BLURRED_LINE_PX = 2.0
#: scales of at least twice this (px) are filtered on the image reduced by 2, 4, ...:
#: the reduced scale stays at least this, where the peak response of a line is within
#: 3.1 % of the full-resolution one wherever the line falls on the blocks (measured
#: for lines of 3 to 9 px; 6.8 % with 2 px; a unit test checks it)
PYRAMID_SCALE_PX = 3.0


def crack_scales(crack_width: tuple[Size, Size], pixel_size: float) -> tuple[float, ...]:
    """Return the scales ``σ`` (px) of a ridge filter for cracks of `crack_width`.

    The Sato filter peaks on a line of width ``w`` at about ``σ = w / 2``. From half
    the narrowest width to half the widest (bounded below by :data:`MIN_SCALE_PX`,
    the top at least :data:`BLURRED_LINE_PX`), the range is cut in intervals of a
    ratio of at most √2 and a scale put at the geometric centre of each: every line
    of the range is within a factor 2^(1/4) of a scale, where its response is at
    least 98 % of its best (``σ² s / (s² + σ²)^(3/2)`` for a Gaussian line of
    standard deviation ``s``, best at ``σ = s √2``).
    """
    narrow, wide = (in_pixels(width, pixel_size, key="crack_width") for width in crack_width)
    if not 0 < narrow <= wide:
        raise InputError(
            f"expected 0 < narrowest <= widest crack width, got {tuple(crack_width)}",
            key="crack_width",
        )
    low = max(narrow / 2, MIN_SCALE_PX)
    high = max(wide / 2, BLURRED_LINE_PX, low)
    count = max(1, math.ceil(2 * math.log2(high / low) - 1e-9))
    edges = np.geomspace(low, high, count + 1)
    return tuple(float(s) for s in np.sqrt(edges[:-1] * edges[1:]))


def reduce_by_blocks(image: np.ndarray, block: int, *, func=np.mean) -> np.ndarray:
    """Return `image` reduced by `block` x `block` blocks (edge-padded), by `func`."""
    if block <= 1:
        return image
    rows, cols = image.shape
    padded = np.pad(image, ((0, -rows % block), (0, -cols % block)), mode="edge")
    blocks = padded.reshape(padded.shape[0] // block, block, padded.shape[1] // block, block)
    if func is np.mean:
        return blocks.mean(axis=(1, 3), dtype=np.float32)
    flat = blocks.transpose(0, 2, 1, 3).reshape(blocks.shape[0], blocks.shape[2], -1)
    return func(flat, axis=2)


def enlarge(coarse: np.ndarray, block: int, shape: tuple[int, int]) -> np.ndarray:
    """Return `coarse` (one value per `block` x `block` block) interpolated to `shape`.

    Bilinear, each value at its block's centre, mirrored at the edges: what
    ``scipy.ndimage.zoom(coarse, block, order=1, mode="grid-mirror", grid_mode=True)``
    gives (a unit test checks it), done as two passes of one interpolation along each
    axis, six times faster on 20 Mpx.
    """
    if block <= 1:
        return coarse[: shape[0], : shape[1]]
    fine = coarse
    for axis, size in enumerate(shape):
        position = (np.arange(size) + 0.5) / block - 0.5
        low = np.floor(position).astype(np.intp)
        weight = (position - low).astype(coarse.dtype)
        last = coarse.shape[axis] - 1
        below = np.take(fine, np.clip(low, 0, last), axis=axis)
        above = np.take(fine, np.clip(low + 1, 0, last), axis=axis)
        weight = weight[:, None] if axis == 0 else weight[None, :]
        fine = below + (above - below) * weight
    return fine


def ridge_strength(flat: np.ndarray, scales: tuple[float, ...]) -> np.ndarray:
    """Return the Sato ridge strength of dark lines in `flat`, the largest over `scales`.

    ``skimage.filters.sato`` (Sato et al., Medical Image Analysis 2 (1998) 143-168) at
    each scale ``σ`` (px); from ``σ >= 2 x`` :data:`PYRAMID_SCALE_PX` on, on `flat`
    reduced by blocks of ``f`` (the largest power of two keeping ``σ / f`` at least
    :data:`PYRAMID_SCALE_PX`) at the scale ``sqrt(σ² - (f² - 1) / 12) / f`` (a block
    mean blurs by a box of ``f`` pixels, variance ``(f² - 1) / 12`` beyond the
    pixel's own), then interpolated back. A line of Gaussian profile and relative
    depth ``c`` gives about ``c x`` :data:`LINE_RESPONSE` along its middle.
    """
    from skimage.filters import sato

    flat = np.asarray(flat, dtype=np.float32)
    by_block: dict[int, list[float]] = {}
    for sigma in scales:
        block = 1
        while sigma / (2 * block) >= PYRAMID_SCALE_PX:
            block *= 2
        by_block.setdefault(block, []).append(sigma)
    strength = np.zeros(flat.shape, dtype=np.float32)
    for block, sigmas in by_block.items():
        reduced = reduce_by_blocks(flat, block)
        # the largest over the scales of one reduction, then brought back once
        coarse = np.zeros(reduced.shape, dtype=np.float32)
        for sigma in sigmas:
            scale = math.sqrt(sigma * sigma - (block * block - 1) / 12) / block
            response = sato(reduced, sigmas=[scale], black_ridges=True, mode="mirror")
            np.maximum(coarse, response, out=coarse)
        np.maximum(strength, enlarge(coarse, block, flat.shape), out=strength)
    return strength


def noise_level(surface: np.ndarray) -> float:
    """Return the standard deviation of the white noise of `surface` (grey levels).

    Immerkær's estimator (Computer Vision and Image Understanding 64 (1996) 300-302):
    the image convolved with the 3 x 3 difference of Laplacians
    ``[[1, -2, 1], [-2, 4, -2], [1, -2, 1]]`` (blind to planes and to smooth
    shading, 6 sigma of a white noise), with the median of its absolute value
    (``0.6745 x 6 sigma``) in place of the mean, so that cracks and edges, a few per
    cent of the pixels, do not count. On every other row and column: the median of
    a quarter of the pixels is as good and 4 times faster.
    """
    from scipy.ndimage import correlate

    kernel = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], dtype=np.float32)
    response = correlate(surface.astype(np.float32, copy=False), kernel, mode="mirror")
    return float(np.median(np.abs(response[::2, ::2]))) / (0.6745 * 6)


def texture_level(values: np.ndarray, *, window: int) -> np.ndarray:
    """Return the median of `values` over blocks of `window` px, interpolated back.

    The surface's typical value at each pixel (its ridge response, its grey level):
    cracks are a minority of the pixels of any block of a few millimetres, so that
    the median is the surface's.
    """
    window = max(2, int(window))
    medians = reduce_by_blocks(values, window, func=np.median).astype(np.float32)
    return enlarge(medians, window, values.shape)


@dataclass(frozen=True, kw_only=True)
class Ridges:
    """Dark lines of crack width: flattened background, Sato ridge filter, hysteresis.

    1. *Flattening*: the background is the image closed by a square wider than the
       cracks (removing them) and smoothed by a Gaussian of `background_scale`;
       the image divided by it has the surface at 1 whatever the light and the
       mottling at larger scales.
    2. *Ridge strength*: :func:`ridge_strength` of the flattened image at the scales of
       the crack widths (:func:`crack_scales`).
    3. *Hysteresis* (Canny 1986; ``skimage.filters.apply_hysteresis_threshold``):
       pixels stronger than a line of contrast `low_contrast` are kept where they
       connect to pixels stronger than one of `high_contrast`. Both thresholds rise
       where the noise floor (:data:`NOISE_RESPONSE`: the sensor noise of
       :func:`noise_level` over the background) or, with `above_texture`, the
       texture floor (:data:`TEXTURE_RATIO` times :func:`texture_level`, for the
       high threshold; the low one keeps its ratio) is larger.

    Parameters
    ----------
    background_scale : float or Pixels
        standard deviation of the Gaussian smoothing the background (m or px):
        larger than the cracks, smaller than the light's variation.
    low_contrast, high_contrast : float
        relative depths (fractions of the surface's grey level) of the faintest line
        kept and of the faintest line that starts a crack.
    above_texture : bool
        raise the thresholds above the surface's texture (default); False keeps the
        contrasts and the noise floor only.
    texture_window : float or Pixels
        side of the blocks over which the texture's level is measured (m or px).
    """

    #: no isotropic closing: gaps are bridged along the cracks
    closing_radius: ClassVar[Size] = 0.0

    background_scale: Size = 1e-3
    low_contrast: float = 0.1
    high_contrast: float = 0.2
    above_texture: bool = True
    texture_window: Size = 2e-3

    def __post_init__(self) -> None:
        if not 0 < self.low_contrast <= self.high_contrast < 1:
            raise InputError(
                "expected 0 < low_contrast <= high_contrast < 1, got "
                f"{self.low_contrast} and {self.high_contrast}",
                key="low_contrast",
            )

    def _background_px(self, pixel_size: float) -> float:
        return in_pixels(self.background_scale, pixel_size, key="background_scale")

    def _texture_px(self, pixel_size: float) -> float:
        return in_pixels(self.texture_window, pixel_size, key="texture_window")

    def check(
        self, shape: tuple[int, int], *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> None:
        """Raise :class:`InputError` if the scales do not fit in an image of `shape`."""
        widest = 2 * math.ceil(3 * max(crack_scales(crack_width, pixel_size))) + 1
        if widest > min(shape):
            raise InputError(
                f"expected cracks narrower than the image ({min(shape)} px), got "
                f"a widest crack width of {describe_size(crack_width[1])}",
                key="crack_width",
            )
        for key, value, size in (
            ("background_scale", self._background_px(pixel_size), self.background_scale),
            ("texture_window", self._texture_px(pixel_size), self.texture_window),
        ):
            if not value > 0:
                raise InputError(f"expected a positive size, got {describe_size(size)}", key=key)

    @staticmethod
    def _window(scales: tuple[float, ...]) -> int:
        """Side (px) of a square wider than a line of the largest scale at half depth."""
        return 2 * math.ceil(2 * max(scales)) + 1

    def background(
        self, surface: np.ndarray, *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> np.ndarray:
        """Return the background of `surface`: the surface without its cracks, smoothed.

        A grey closing by a square of side ``2 ceil(2 σ_max) + 1`` (wider than a line
        of scale ``σ_max`` at half depth) removes the dark lines; the Gaussian
        smoothing is done on the closing reduced by blocks of about a quarter of its
        standard deviation (the background is smooth at that scale) and interpolated
        back, 20 times faster than at full resolution.
        """
        from scipy import ndimage

        side = self._window(crack_scales(crack_width, pixel_size))
        closed = ndimage.grey_closing(surface, size=(side, side), mode="mirror")
        sigma = self._background_px(pixel_size)
        block = max(1, int(sigma // 4))
        coarse = ndimage.gaussian_filter(
            reduce_by_blocks(closed, block), sigma / block, mode="mirror"
        )
        return np.maximum(enlarge(coarse, block, closed.shape), 1e-3)

    def segment(
        self, surface: np.ndarray, *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> Segmentation:
        """Return the line mask, the crack pixels and the dark pixels of `surface`.

        The line mask is the hysteresis of the ridge strength: as wide as the filter.
        The crack pixels are the pixels of the line mask darker than half-way from the
        background to the darkest pixel within the closing's window (the crack's full
        width at half depth); the dark pixels, those darker than the surface's median
        grey level (over blocks of twice `texture_window`) by the contrast that starts a
        crack.
        """
        from scipy import ndimage
        from skimage.filters import apply_hysteresis_threshold

        scales = crack_scales(crack_width, pixel_size)
        grey = surface.astype(np.float32)
        background = self.background(grey, pixel_size=pixel_size, crack_width=crack_width)
        flat = grey / background
        strength = ridge_strength(flat, scales)
        ratio = self.high_contrast / self.low_contrast
        noise = NOISE_RESPONSE / min(scales) * noise_level(grey)
        floor = np.maximum(LINE_RESPONSE * self.low_contrast, noise / background)
        if self.above_texture:
            texture = texture_level(strength, window=round(self._texture_px(pixel_size)))
            np.maximum(floor, TEXTURE_RATIO * texture / ratio, out=floor)
        lines = apply_hysteresis_threshold(strength / floor, 1.0, ratio)
        darkest = ndimage.minimum_filter(flat, self._window(scales), mode="mirror")
        return Segmentation(
            lines=lines,
            cracks=lines & (flat <= (1 + darkest) / 2),
            dark=self._dark(grey, pixel_size=pixel_size),
        )

    def _dark(self, grey: np.ndarray, *, pixel_size: float) -> np.ndarray:
        # against the median grey level over blocks of twice the texture window: a void or
        # a crack wider than the closing's window is removed from neither the closing's
        # background nor a smaller block's median, and would not be dark against them
        window = round(2 * self._texture_px(pixel_size))
        return grey < (1 - self.high_contrast) * texture_level(grey, window=window)

    def dark_pixels(
        self, surface: np.ndarray, *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> np.ndarray:
        """Return the dark pixels of `surface` (see :meth:`segment`), without the filter."""
        return self._dark(surface.astype(np.float32), pixel_size=pixel_size)

    def describe(self, *, pixel_size: float, crack_width: tuple[Size, Size]) -> dict:
        return {
            "method": "ridges",
            "scales_px": list(crack_scales(crack_width, pixel_size)),
            "background_scale_m": self._background_px(pixel_size) * pixel_size,
            "low_contrast": self.low_contrast,
            "high_contrast": self.high_contrast,
            "above_texture": self.above_texture,
            "texture_window_m": self._texture_px(pixel_size) * pixel_size,
        }
