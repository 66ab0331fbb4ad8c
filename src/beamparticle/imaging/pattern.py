"""Measures of a whole crack pattern: crack area, crack length and cell count per unit area.

How plausible the network found is, is :mod:`~beamparticle.imaging.quality`'s.
"""

from __future__ import annotations

import numpy as np

from beamparticle.imaging.regions import Regions

__all__ = [
    "KULPA_AXIAL",
    "KULPA_DIAGONAL",
    "crack_area_fraction",
    "skeleton_length",
    "region_density",
]

#: Kulpa (1977) weights of axial and diagonal steps of an 8-connected digital curve:
#: unbiased length for isotropic orientations, within about 5 % for any one direction
#: (plain 1 and sqrt(2) over-estimate lengths by 5.5 % on average).
KULPA_AXIAL = 0.948
KULPA_DIAGONAL = 1.343


def crack_area_fraction(cracks: np.ndarray) -> float:
    """Return the fraction of the image's pixels that are crack (dimensionless)."""
    return float(np.count_nonzero(cracks)) / cracks.size


def skeleton_length(skeleton: np.ndarray, *, pixel_size: float) -> float:
    """Return the length (m) of the one-pixel, 8-connected crack lines `skeleton`.

    Each pair of neighbouring skeleton pixels is a step of the digital curve: an axial
    step, or a diagonal one where no axial path joins the pair (a corner of three
    pixels is two axial steps, not two plus a diagonal). Steps are weighted as in
    Kulpa, Computer Graphics and Image Processing 6 (1977) 434-451.
    """
    s = np.asarray(skeleton, dtype=bool)
    axial = np.count_nonzero(s[:, :-1] & s[:, 1:]) + np.count_nonzero(s[:-1, :] & s[1:, :])
    top_left, top_right = s[:-1, :-1], s[:-1, 1:]
    bottom_left, bottom_right = s[1:, :-1], s[1:, 1:]
    diagonal = np.count_nonzero(
        top_left & bottom_right & ~top_right & ~bottom_left
    ) + np.count_nonzero(top_right & bottom_left & ~top_left & ~bottom_right)
    return float(KULPA_AXIAL * axial + KULPA_DIAGONAL * diagonal) * pixel_size


def region_density(
    regions: Regions, *, image_shape: tuple[int, int], face_share: float = 1.0
) -> float:
    """Return the number of regions per unit area (1/m²), corrected for the border.

    Large regions are more often cut by the image border and dropped; the
    Miles-Lantuéjoul estimator weights each kept region by the inverse of the
    fraction of translated frames that would contain it whole:
    ``N_A = sum_i 1 / ((W - w_i) (H - h_i))``, with ``W x H`` the image and
    ``w_i x h_i`` the bounding box of region ``i`` (Lantuéjoul, J. Microscopy 119
    (1980) 11-18; Ohser and Mücklich, Statistical analysis of microstructures, 2000).
    When the specimen's face covers only `face_share` of the image, the frames are
    that much smaller: the estimate is divided by it (exact for a face that is the
    image shrunk alike in both directions, an approximation otherwise).
    """
    if regions.count == 0:
        return 0.0
    rows, cols = image_shape
    frame_width = cols * regions.pixel_size
    frame_height = rows * regions.pixel_size
    inside = (frame_width - regions.bbox_width) * (frame_height - regions.bbox_height)
    return float(np.sum(1.0 / inside)) / face_share
