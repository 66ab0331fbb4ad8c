"""Binarisation: which pixels of a grey image are crack.

Three strategies, passed as objects:

- :class:`Ridges` (the default): thin dark lines, not blobs or shading. The
  background (light and mottling at the millimetre scale) is divided out, a ridge
  filter tuned to the crack widths (Sato) measures how much each pixel looks like the
  middle of a dark line, and a hysteresis threshold keeps the faint stretches of a
  crack attached to strong ones; the thresholds rise where the sensor noise does.
- :class:`Otsu`: one global threshold of the grey levels, for evenly lit, clean
  images.
- :class:`Sauvola`: a local threshold from the mean and standard deviation in a
  window, for uneven lighting.

All see cracks as dark on a light surface; :func:`crack_mask` flips the image first
when cracks are light (``invert=True``). Each strategy's ``segment`` gives the *line
mask* (whose skeleton is the crack network; ``dark_pixels``) and the *crack pixels*
(the pixels of the cracks themselves, for the crack area); they are the same mask for
the grey-level thresholds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging.units import Pixels, Size, describe_size, in_pixels

__all__ = ["LINE_RESPONSE", "NOISE_RESPONSE", "Otsu", "Ridges", "Sauvola", "crack_mask"]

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
#: smallest scale of the ridge filter (px): scikit-image's Hessian uses an 8 sigma
#: kernel above 1 px and a 100 sigma one (12 times slower) at or below; finer scales
#: see nothing more in a photograph, whose optics blur by about a pixel
MIN_SCALE_PX = 1.05
#: largest scale of the ridge filter at least (px): a line blurred by the optics
#: (sigma of 1 to 2 px) is that wide however thin the crack
BLURRED_LINE_PX = 2.0


class _GreyLevels:
    """What the grey-level thresholds share: their dark pixels are the crack pixels."""

    #: the gap-closing radius these masks need (cracks of a few pixels with gaps)
    closing_radius: ClassVar[Size] = Pixels(3)

    def segment(self, surface: np.ndarray, *, pixel_size: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the line mask and the crack pixels of `surface`: both the dark pixels."""
        dark = self.dark_pixels(surface, pixel_size=pixel_size)
        return dark, dark


@dataclass(frozen=True)
class Otsu(_GreyLevels):
    """Global Otsu threshold (Otsu 1979): minimises the grey variance inside each class.

    Parameters
    ----------
    min_contrast : float, optional
        smallest difference between the mean grey levels of the surface and crack
        classes (grey levels in [0, 1]) for the image to be considered cracked. Otsu
        always splits an image in two, even pure noise; below this contrast the image
        has no crack.
    """

    min_contrast: float = 0.1

    def __post_init__(self) -> None:
        if not 0 <= self.min_contrast < 1:
            raise InputError(
                f"expected a contrast in [0, 1), got {self.min_contrast}", key="min_contrast"
            )

    def check(self, shape: tuple[int, int], *, pixel_size: float) -> None:
        """Any image suits a global threshold."""

    @staticmethod
    def threshold(surface: np.ndarray) -> float:
        """Return Otsu's threshold of `surface`, centred on the plateau of optima.

        When the two grey levels are well apart (a clean or rendered image), every
        threshold between them separates the classes equally well, and
        ``skimage.filters.threshold_otsu`` returns the first, at the very edge of the
        dark class: a pixel half covered by a crack would read as surface. Otsu on
        the mirrored histogram finds the last optimum; the mean of the two is the
        middle of the plateau, and is Otsu's threshold (to half a histogram bin) when
        the optimum is unique.
        """
        from skimage.exposure import histogram
        from skimage.filters import threshold_otsu

        counts, centres = histogram(surface, nbins=256, source_range="image")
        first = threshold_otsu(hist=(counts, centres))
        last = -threshold_otsu(hist=(counts[::-1], -centres[::-1]))
        return 0.5 * (first + last)

    def dark_pixels(self, surface: np.ndarray, *, pixel_size: float) -> np.ndarray:
        """Return the mask of the pixels of `surface` below the Otsu threshold."""
        if float(surface.max()) - float(surface.min()) <= self.min_contrast:
            return np.zeros(surface.shape, dtype=bool)
        dark = surface < self.threshold(surface)
        contrast = surface.mean(where=~dark) - surface.mean(where=dark) if dark.any() else 0.0
        if contrast < self.min_contrast:
            return np.zeros(surface.shape, dtype=bool)
        return dark

    def describe(self, *, pixel_size: float) -> dict:
        return {"method": "otsu", "min_contrast": self.min_contrast}


@dataclass(frozen=True)
class Sauvola(_GreyLevels):
    """Local Sauvola threshold (Sauvola and Pietikäinen 2000).

    ``T = m (1 + k (s / R - 1))`` with ``m`` and ``s`` the mean and standard deviation
    of the grey levels in a square window around each pixel. A flat, noisy surface has
    ``s`` much smaller than ``R`` and stays above ``T``: no false cracks.

    Parameters
    ----------
    window : float or Pixels, optional
        side of the window, in m or :class:`Pixels` (rounded to an odd pixel count);
        a few times the crack width, smaller than the scale of the light variation.
    k : float, optional
        sensitivity (0.2 to 0.5 in the literature).
    dynamic_range : float, optional
        ``R``, the standard deviation of maximal contrast; 0.5 for grey levels in
        [0, 1] (Sauvola's 128 for 8-bit images).
    """

    window: Size = field(default_factory=lambda: Pixels(51))
    k: float = 0.2
    dynamic_range: float = 0.5

    def __post_init__(self) -> None:
        if not 0 < self.k < 1:
            raise InputError(f"expected 0 < k < 1, got {self.k}", key="sauvola_k")
        if not self.dynamic_range > 0:
            raise InputError(
                f"expected a positive dynamic range, got {self.dynamic_range}",
                key="sauvola_dynamic_range",
            )

    def window_pixels(self, pixel_size: float) -> int:
        """Return the window side in pixels: the nearest odd integer, at least 3."""
        side = in_pixels(self.window, pixel_size, key="sauvola_window")
        # ties (an even side) go up; the tolerance absorbs the rounding of side / pixel
        return max(3, 2 * int(np.floor(side / 2 + 1e-9)) + 1)

    def check(self, shape: tuple[int, int], *, pixel_size: float) -> None:
        """Raise :class:`InputError` if the window does not fit in an image of `shape`."""
        side = self.window_pixels(pixel_size)
        if side > min(shape):
            raise InputError(
                f"expected a window smaller than the image ({min(shape)} px), "
                f"got {describe_size(self.window)} = {side} px",
                key="sauvola_window",
            )

    def threshold(self, surface: np.ndarray, *, pixel_size: float) -> np.ndarray:
        """Return the local threshold ``T`` at each pixel of `surface`.

        Equal (to 1e-4 grey levels) to ``skimage.filters.threshold_sauvola(surface,
        window_size, k=k, r=dynamic_range)``, computed with two separable box filters
        (``scipy.ndimage.uniform_filter``, mirrored borders as scikit-image) in single
        precision instead of integral images in double: 5 times faster on a
        4000 x 4000 image (0.65 s against 3.5 s on the reference machine).
        """
        from scipy.ndimage import uniform_filter

        self.check(surface.shape, pixel_size=pixel_size)
        side = self.window_pixels(pixel_size)
        # single precision halves the memory traffic (2.5 times faster at 16 Mpx); the
        # threshold moves by less than 1e-4 grey levels, far below any noise
        grey = surface.astype(np.float32)
        mean = uniform_filter(grey, side, mode="mirror")
        mean_square = uniform_filter(grey * grey, side, mode="mirror")
        deviation = np.sqrt(np.clip(mean_square - mean * mean, 0.0, None))
        return mean * (1.0 + self.k * (deviation / self.dynamic_range - 1.0))

    def dark_pixels(self, surface: np.ndarray, *, pixel_size: float) -> np.ndarray:
        """Return the mask of the pixels of `surface` below the local Sauvola threshold."""
        return surface < self.threshold(surface, pixel_size=pixel_size)

    def describe(self, *, pixel_size: float) -> dict:
        side = self.window_pixels(pixel_size)
        return {
            "method": "sauvola",
            "window_px": side,
            "window_m": side * pixel_size,
            "k": self.k,
            "dynamic_range": self.dynamic_range,
        }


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


@dataclass(frozen=True, kw_only=True)
class Ridges:
    """Dark lines of crack width: flattened background, Sato ridge filter, hysteresis.

    1. *Flattening*: the background is the image closed by a square wider than the
       cracks (removing them) and smoothed by a Gaussian of `background_scale`;
       the image divided by it has the surface at 1 whatever the light and the
       mottling at larger scales.
    2. *Ridge strength*: the Sato filter (Sato et al., Medical Image Analysis 2
       (1998) 143-168; ``skimage.filters.sato``), ``σ² λ₊`` with ``λ₊`` the larger
       eigenvalue of the Hessian, the largest over scales ``σ`` spanning half the
       narrowest crack width to half the widest (:meth:`scales`). A line of
       Gaussian profile and relative depth ``c`` gives
       ``c x`` :data:`LINE_RESPONSE` (0.385 c).
    3. *Hysteresis* (Canny 1986; ``skimage.filters.apply_hysteresis_threshold``):
       pixels stronger than a line of contrast `low_contrast` are kept where they
       connect to pixels stronger than one of `high_contrast`. Both thresholds rise
       to the response a white noise exceeds at 0.1 % of the pixels
       (:data:`NOISE_RESPONSE` over the smallest scale, times the relative noise:
       the sensor noise of :func:`noise_level` over the background) where it is
       larger: in the dark corners of a vignetted photograph, noise is relatively
       stronger.

    Parameters
    ----------
    crack_width : tuple of float or Pixels
        ``(narrowest, widest)`` crack width to respond to (m or px).
    background_scale : float or Pixels
        standard deviation of the Gaussian smoothing the background (m or px):
        larger than the cracks, smaller than the light's variation.
    low_contrast, high_contrast : float
        relative depths (fractions of the surface's grey level) of the faintest line
        kept and of the faintest line that starts a crack.
    """

    #: no isotropic closing: gaps are bridged along the cracks
    closing_radius: ClassVar[Size] = 0.0

    crack_width: tuple[Size, Size] = (5e-5, 2e-4)
    background_scale: Size = 1e-3
    low_contrast: float = 0.1
    high_contrast: float = 0.2

    def __post_init__(self) -> None:
        if not 0 < self.low_contrast <= self.high_contrast < 1:
            raise InputError(
                "expected 0 < low_contrast <= high_contrast < 1, got "
                f"{self.low_contrast} and {self.high_contrast}",
                key="low_contrast",
            )

    def scales(self, pixel_size: float) -> tuple[float, ...]:
        """Return the scales ``σ`` of the ridge filter (px).

        The Sato filter peaks on a line of width ``w`` at about ``σ = w / 2``. From
        half the narrowest width to half the widest (bounded below by
        :data:`MIN_SCALE_PX`, the top at least :data:`BLURRED_LINE_PX`), the range is
        cut in intervals of a ratio of at most √2 and a scale put at the geometric
        centre of each: every line of the range is within a factor 2^(1/4) of a
        scale, where its response is at least 98 % of its best
        (``σ² s / (s² + σ²)^(3/2)`` for a Gaussian line of standard deviation ``s``,
        best at ``σ = s √2``).
        """
        narrow, wide = (
            in_pixels(width, pixel_size, key="crack_width") for width in self.crack_width
        )
        if not 0 < narrow <= wide:
            raise InputError(
                f"expected 0 < narrowest <= widest crack width, got {self.crack_width}",
                key="crack_width",
            )
        low = max(narrow / 2, MIN_SCALE_PX)
        high = max(wide / 2, BLURRED_LINE_PX, low)
        count = max(1, math.ceil(2 * math.log2(high / low) - 1e-9))
        edges = np.geomspace(low, high, count + 1)
        return tuple(float(s) for s in np.sqrt(edges[:-1] * edges[1:]))

    def _background_px(self, pixel_size: float) -> float:
        return in_pixels(self.background_scale, pixel_size, key="background_scale")

    def check(self, shape: tuple[int, int], *, pixel_size: float) -> None:
        """Raise :class:`InputError` if the scales do not fit in an image of `shape`."""
        widest = 2 * math.ceil(3 * max(self.scales(pixel_size))) + 1
        if widest > min(shape):
            raise InputError(
                f"expected cracks narrower than the image ({min(shape)} px), got "
                f"a widest crack width of {describe_size(self.crack_width[1])}",
                key="crack_width",
            )
        if not self._background_px(pixel_size) > 0:
            raise InputError(
                f"expected a positive size, got {describe_size(self.background_scale)}",
                key="background_scale",
            )

    def background(self, surface: np.ndarray, *, pixel_size: float) -> np.ndarray:
        """Return the background of `surface`: the surface without its cracks, smoothed.

        A grey closing by a square of side ``2 ceil(2 σ_max) + 1`` (wider than a line
        of scale ``σ_max`` at half depth) removes the dark lines; the Gaussian
        smoothing is done on the closing reduced by blocks of about a quarter of its
        standard deviation (the background is smooth at that scale) and interpolated
        back, 20 times faster than at full resolution.
        """
        from scipy import ndimage

        side = self._window(pixel_size)
        closed = ndimage.grey_closing(surface, size=(side, side), mode="mirror")
        sigma = self._background_px(pixel_size)
        block = max(1, int(sigma // 4))
        rows, cols = closed.shape
        padded = np.pad(closed, ((0, -rows % block), (0, -cols % block)), mode="edge")
        coarse = padded.reshape(
            padded.shape[0] // block, block, padded.shape[1] // block, block
        ).mean(axis=(1, 3))
        coarse = ndimage.gaussian_filter(coarse, sigma / block, mode="mirror")
        if block > 1:
            coarse = ndimage.zoom(coarse, block, order=1, mode="grid-mirror", grid_mode=True)
        return np.maximum(coarse[:rows, :cols], 1e-3)

    def strength(
        self, surface: np.ndarray, *, pixel_size: float, background: np.ndarray | None = None
    ) -> np.ndarray:
        """Return the ridge strength of `surface` over its `background` (relative depth).

        A line of Gaussian profile, relative depth ``c`` and a width within
        `crack_width` gives about ``c x`` :data:`LINE_RESPONSE` along its middle.
        """
        from skimage.filters import sato

        grey = surface.astype(np.float32)
        if background is None:
            background = self.background(grey, pixel_size=pixel_size)
        flat = grey / background
        return sato(flat, sigmas=self.scales(pixel_size), black_ridges=True, mode="mirror")

    def _window(self, pixel_size: float) -> int:
        """Side (px) of a square wider than a line of the largest scale at half depth."""
        return 2 * math.ceil(2 * max(self.scales(pixel_size))) + 1

    def segment(self, surface: np.ndarray, *, pixel_size: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the line mask and the crack pixels of `surface`.

        The line mask is the hysteresis of the ridge strength: as wide as the filter.
        The crack pixels are the pixels of the line mask darker than half-way from the
        background to the darkest pixel within :meth:`_window` (the crack's full width
        at half depth).
        """
        from scipy import ndimage
        from skimage.filters import apply_hysteresis_threshold

        grey = surface.astype(np.float32)
        background = self.background(grey, pixel_size=pixel_size)
        strength = self.strength(grey, pixel_size=pixel_size, background=background)
        low = LINE_RESPONSE * self.low_contrast
        noise = NOISE_RESPONSE / min(self.scales(pixel_size)) * noise_level(grey)
        floor = np.maximum(low, noise / background)
        lines = apply_hysteresis_threshold(
            strength / floor, 1.0, self.high_contrast / self.low_contrast
        )
        flat = grey / background
        darkest = ndimage.minimum_filter(flat, self._window(pixel_size), mode="mirror")
        return lines, lines & (flat <= (1 + darkest) / 2)

    def dark_pixels(self, surface: np.ndarray, *, pixel_size: float) -> np.ndarray:
        """Return the line mask of `surface` (see :meth:`segment`)."""
        return self.segment(surface, pixel_size=pixel_size)[0]

    def describe(self, *, pixel_size: float) -> dict:
        return {
            "method": "ridges",
            "crack_width_m": [
                in_pixels(w, pixel_size, key="crack_width") * pixel_size for w in self.crack_width
            ],
            "scales_px": list(self.scales(pixel_size)),
            "background_scale_m": self._background_px(pixel_size) * pixel_size,
            "low_contrast": self.low_contrast,
            "high_contrast": self.high_contrast,
        }


def crack_mask(
    grey: np.ndarray,
    *,
    method: Otsu | Sauvola | Ridges,
    pixel_size: float,
    invert: bool = False,
) -> np.ndarray:
    """Return the boolean mask of the crack pixels of the grey image `grey` (values in [0, 1]).

    Cracks are dark on a light surface, or light on a dark one if `invert`. The
    mask is the line mask of `method` (``method.dark_pixels``).
    """
    surface = 1.0 - grey if invert else grey
    return method.dark_pixels(surface, pixel_size=pixel_size)
