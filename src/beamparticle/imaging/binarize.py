"""Binarisation: which pixels of a grey image are crack.

Strategies, passed as objects (the :class:`Threshold` protocol):

- :class:`~beamparticle.imaging.ridges.Ridges` (the default, in its own module): thin
  dark lines, not blobs, shading or texture: the background divided out, a multiscale
  ridge filter at the crack widths, a hysteresis threshold above the noise and the
  texture.
- :class:`Otsu`: one global threshold of the grey levels, for evenly lit, clean
  images.
- :class:`Sauvola`: a local threshold from the mean and standard deviation in a
  window, for uneven lighting.
- :class:`~beamparticle.imaging.segmenter.Trained`: a pixel classifier learnt from
  labelled images of the same surface (:mod:`~beamparticle.imaging.segmenter`).

All see cracks as dark on a light surface; :func:`crack_mask` flips the image first
when cracks are light (``invert=True``). Each strategy's ``segment`` gives a
:class:`~beamparticle.imaging.segmentation.Segmentation`: the *line mask* (whose
skeleton is the crack network), the *crack pixels* (for the crack area) and the *dark
pixels*; they are one mask for the grey-level thresholds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging.ridges import Ridges
from beamparticle.imaging.segmentation import DEFAULT_CRACK_WIDTH, Segmentation
from beamparticle.imaging.units import Pixels, Size, describe_size, in_pixels

__all__ = ["Otsu", "Ridges", "Sauvola", "Threshold", "crack_mask"]


class Threshold(Protocol):
    """What the pipeline asks of a binarisation strategy (sizes in m or :class:`Pixels`)."""

    #: the gap-closing radius its masks need when the options do not give one
    closing_radius: ClassVar[Size]

    def segment(
        self, surface: np.ndarray, *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> Segmentation:
        """Return the masks of the grey `surface` (cracks dark, values in [0, 1])."""

    def check(
        self, shape: tuple[int, int], *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> None:
        """Raise :class:`InputError` naming the option if it cannot run on `shape`."""

    def describe(self, *, pixel_size: float, crack_width: tuple[Size, Size]) -> dict:
        """Return the strategy's resolved options, for ``summary.json``."""


class _GreyLevels:
    """What the grey-level thresholds share: their dark pixels are the crack pixels."""

    #: the gap-closing radius these masks need (cracks of a few pixels with gaps)
    closing_radius: ClassVar[Size] = Pixels(3)

    def segment(
        self,
        surface: np.ndarray,
        *,
        pixel_size: float,
        crack_width: tuple[Size, Size] | None = None,
    ) -> Segmentation:
        """Return the masks of `surface`: line mask, crack and dark pixels are one mask.

        `crack_width` is not used: a grey-level threshold sees any width.
        """
        dark = self.dark_pixels(surface, pixel_size=pixel_size)
        return Segmentation(lines=dark, cracks=dark, dark=dark)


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

    def check(
        self,
        shape: tuple[int, int],
        *,
        pixel_size: float,
        crack_width: tuple[Size, Size] | None = None,
    ) -> None:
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

    def describe(self, *, pixel_size: float, crack_width: tuple[Size, Size] | None = None) -> dict:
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

    def check(
        self,
        shape: tuple[int, int],
        *,
        pixel_size: float,
        crack_width: tuple[Size, Size] | None = None,
    ) -> None:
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

    def describe(self, *, pixel_size: float, crack_width: tuple[Size, Size] | None = None) -> dict:
        side = self.window_pixels(pixel_size)
        return {
            "method": "sauvola",
            "window_px": side,
            "window_m": side * pixel_size,
            "k": self.k,
            "dynamic_range": self.dynamic_range,
        }


def crack_mask(
    grey: np.ndarray,
    *,
    method: Threshold,
    pixel_size: float,
    invert: bool = False,
    crack_width: tuple[Size, Size] = DEFAULT_CRACK_WIDTH,
) -> np.ndarray:
    """Return the boolean line mask of the grey image `grey` (values in [0, 1]).

    Cracks are dark on a light surface, or light on a dark one if `invert`. The
    mask is the line mask of `method`'s segmentation.
    """
    surface = 1.0 - grey if invert else grey
    return method.segment(surface, pixel_size=pixel_size, crack_width=crack_width).lines
