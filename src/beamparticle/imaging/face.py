"""The specimen's face: the part of a photograph that is the cracked surface.

A photograph of a specimen often shows what lies beyond its face (the table, a black
cloth, the shadow below a prism). The face's edge is then the strongest dark line of
the image, and with the image border it closes a sliver cell. Three strategies, passed
as objects:

- :class:`AutoFace` (the default): the background is found as a large, thick region
  touching the image border whose grey level is far from the face's (much darker, or
  much lighter);
- :class:`WholeImage`: the whole (cropped) image is the face;
- :class:`FaceMask`: a mask given by the user (white on the face), for the cases the
  automatic detection cannot tell.

Each gives the *outside*: the pixels that are not the face. The pipeline grey-fills
them before filtering, keeps no crack line within the filter's reach of them, and
counts a region that touches them as cut, like one cut by the image border.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging.ridges import reduce_by_blocks
from beamparticle.imaging.units import Size, in_pixels

__all__ = [
    "BACKGROUND_CONTRAST",
    "BACKGROUND_RATIO",
    "BACKGROUND_SHARE",
    "BACKGROUND_THICKNESS",
    "AutoFace",
    "FaceFinder",
    "FaceMask",
    "WholeImage",
    "face_margin",
]

#: least difference of grey level (in [0, 1]) between the background and the face's
#: median: a grey specimen on a black or white table differs by 0.4 or more, a light
#: patch of paint or a pale aggregate by less than 0.1
BACKGROUND_CONTRAST = 0.25
#: the background is darker than this fraction of the face's grey level (or lighter:
#: its complement to white is less than this fraction of the face's)
BACKGROUND_RATIO = 0.25
#: least share of the image a background region covers
BACKGROUND_SHARE = 0.01
#: least thickness of a background region, as a fraction of the image's smaller side
#: (and at least four times the widest crack): cracks, voids and wide crack mouths
#: are thinner
BACKGROUND_THICKNESS = 0.06


class FaceFinder(Protocol):
    """How the pipeline finds the specimen's face in a (cropped) grey image."""

    def outside(
        self,
        grey: np.ndarray,
        *,
        pixel_size: float,
        crack_width: tuple[Size, Size],
        crop: tuple[int, int, int, int] | None,
    ) -> np.ndarray:
        """Return the mask of the pixels of `grey` that are not the face."""

    def describe(self) -> dict:
        """Return the strategy, for ``summary.json``."""

    def check(self, shape: tuple[int, int], *, crop: tuple[int, int, int, int] | None) -> None:
        """Raise :class:`InputError` naming ``face`` if it cannot serve an image of `shape`."""


@dataclass(frozen=True)
class WholeImage:
    """The whole (cropped) image is the face."""

    def outside(self, grey, *, pixel_size, crack_width, crop) -> np.ndarray:
        return np.zeros(grey.shape, dtype=bool)

    def check(self, shape, *, crop) -> None:
        """Any image is its own face."""

    def describe(self) -> dict:
        return {"method": "whole"}


@dataclass(frozen=True, eq=False)
class FaceMask:
    """A mask of the face given by the user: ``(rows, cols)`` booleans, True on the face.

    It has the shape of the whole image; a crop of the image crops it alike.
    """

    mask: np.ndarray
    source: str = "array"

    def __post_init__(self) -> None:
        mask = np.asarray(self.mask)
        if mask.ndim != 2 or mask.dtype != bool:
            raise InputError(
                f"expected a (rows, cols) boolean mask, got an array of shape {mask.shape} "
                f"and type {mask.dtype}",
                key="face",
            )
        if not mask.any():
            raise InputError("expected a mask with some face (white) pixels, got none", key="face")

    def check(self, shape, *, crop) -> None:
        """Raise :class:`InputError` unless the mask has the shape of the whole image."""
        rows, cols = self.mask.shape
        if (rows, cols) != tuple(shape[:2]):
            raise InputError(
                f"expected a face mask of the image's size ({shape[1]} x {shape[0]} px), "
                f"got {cols} x {rows} px",
                key="face",
            )

    def outside(self, grey, *, pixel_size, crack_width, crop) -> np.ndarray:
        mask = self.mask
        if crop is not None:
            left, top, right, bottom = crop
            mask = mask[top:bottom, left:right]
        if mask.shape != grey.shape:
            raise InputError(
                f"expected a face mask of the image's size, got {self.mask.shape[1]} x "
                f"{self.mask.shape[0]} px",
                key="face",
            )
        return ~mask

    def describe(self) -> dict:
        return {"method": "mask", "source": self.source}


@dataclass(frozen=True)
class AutoFace:
    """The face against a background much darker or much lighter than it.

    On the image reduced by blocks of the widest crack's width (cracks are then at
    most a block wide): the pixels farther than :data:`BACKGROUND_CONTRAST` from the
    face's median grey level and beyond :data:`BACKGROUND_RATIO` of it (darker, or
    lighter), opened by a disk of :data:`BACKGROUND_THICKNESS` of the image's smaller
    side (at least four widest cracks), in parts that touch the image border and
    cover at least :data:`BACKGROUND_SHARE` of it, the edge then placed to the pixel
    within a block of it. No such part: the whole image is the face.
    """

    def outside(self, grey, *, pixel_size, crack_width, crop) -> np.ndarray:
        from scipy import ndimage
        from skimage.morphology import disk, opening

        widest = in_pixels(crack_width[1], pixel_size, key="crack_width")
        block = max(1, math.floor(widest))
        reduced = reduce_by_blocks(np.asarray(grey, dtype=np.float32), block)
        level = float(np.median(reduced))
        dark = (reduced < level - BACKGROUND_CONTRAST) & (reduced < BACKGROUND_RATIO * level)
        light = (reduced > level + BACKGROUND_CONTRAST) & (
            1 - reduced < BACKGROUND_RATIO * (1 - level)
        )
        thickness = max(4 * widest, BACKGROUND_THICKNESS * min(grey.shape))
        radius = max(1, round(thickness / 2 / block))
        background = np.zeros(reduced.shape, dtype=bool)
        for candidate in (dark, light):
            if not candidate.any() or 2 * radius + 1 > min(reduced.shape):
                continue
            labels, _ = ndimage.label(opening(candidate, disk(radius, decomposition="sequence")))
            area = np.bincount(labels.ravel())
            edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
            large = edge[(edge > 0) & (area[edge] >= BACKGROUND_SHARE * labels.size)]
            background |= np.isin(labels, large)
        if not background.any():
            return np.zeros(grey.shape, dtype=bool)
        return _refined(background, block, np.asarray(grey), level)

    def check(self, shape, *, crop) -> None:
        """Any image may show its face against a background, or none."""

    def describe(self) -> dict:
        return {"method": "auto"}


def _refined(background: np.ndarray, block: int, grey: np.ndarray, level: float) -> np.ndarray:
    """Return the background found on blocks, its edge placed to the pixel.

    Within a block of the blocks' edge, a pixel is background if it passes the same
    grey-level test as the blocks (darker or lighter than the face by the thresholds),
    the image smoothed by a pixel first (its noise would fray the edge).
    """
    from scipy import ndimage

    def full(mask):
        grown = np.repeat(np.repeat(mask, block, axis=0), block, axis=1)
        return grown[: grey.shape[0], : grey.shape[1]]

    core = full(ndimage.binary_erosion(background, border_value=1))
    band = full(ndimage.binary_dilation(background)) & ~core
    smooth = ndimage.gaussian_filter(grey.astype(np.float32), 1.0)
    far = (
        (smooth < level - BACKGROUND_CONTRAST) & (smooth < BACKGROUND_RATIO * level)
        if level - float(np.median(grey[full(background)])) > 0
        else (smooth > level + BACKGROUND_CONTRAST) & (1 - smooth < BACKGROUND_RATIO * (1 - level))
    )
    return core | (band & far)


def face_margin(outside: np.ndarray, *, reach: float) -> np.ndarray:
    """Return `outside` grown by `reach` px: where a filter sees the face's edge."""
    from scipy import ndimage

    if not outside.any():
        return outside.copy()
    return ndimage.distance_transform_edt(~outside) <= reach
