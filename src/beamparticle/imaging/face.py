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


@dataclass(frozen=True)
class WholeImage:
    """The whole (cropped) image is the face."""

    def outside(self, grey, *, pixel_size, crack_width, crop) -> np.ndarray:
        return np.zeros(grey.shape, dtype=bool)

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

    def outside(self, grey, *, pixel_size, crack_width, crop) -> np.ndarray:
        from beamparticle.imaging.io import crop_shape

        rows, cols = self.mask.shape
        if crop is not None:
            if crop_shape((rows, cols), crop) != grey.shape:
                raise InputError(
                    f"expected a face mask of the image's size, got {cols} x {rows} px",
                    key="face",
                )
            left, top, right, bottom = crop
            mask = self.mask[top:bottom, left:right]
        else:
            mask = self.mask
        if mask.shape != grey.shape:
            raise InputError(
                f"expected a face mask of the image's size ({grey.shape[1]} x "
                f"{grey.shape[0]} px), got {cols} x {rows} px",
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
    cover at least :data:`BACKGROUND_SHARE` of it. No such part: the whole image is
    the face.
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
        full = np.repeat(np.repeat(background, block, axis=0), block, axis=1)
        return full[: grey.shape[0], : grey.shape[1]]

    def describe(self) -> dict:
        return {"method": "auto"}


def face_margin(outside: np.ndarray, *, reach: float) -> np.ndarray:
    """Return `outside` grown by `reach` px: where a filter sees the face's edge."""
    from scipy import ndimage

    if not outside.any():
        return outside.copy()
    return ndimage.distance_transform_edt(~outside) <= reach
