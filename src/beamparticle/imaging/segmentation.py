"""What a binarisation strategy gives: the masks the rest of the pipeline cleans."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DEFAULT_CRACK_WIDTH", "Segmentation"]

#: narrowest and widest crack of a photograph of a drying concrete face (m): from
#: 50 µm (a pixel at the reference study's 50 µm) to 0.5 mm (10 px there)
DEFAULT_CRACK_WIDTH = (5e-5, 5e-4)


@dataclass(frozen=True)
class Segmentation:
    """The masks of a segmented crack image, ``(rows, cols)`` booleans.

    Attributes
    ----------
    lines : ndarray
        the line mask, whose skeleton is the crack network (as wide as the filter that
        found it).
    cracks : ndarray
        the pixels of the cracks themselves (for the crack area), within `lines`.
    dark : ndarray
        the pixels darker than the surface by at least the faintest crack's contrast:
        what tells the inside of a wide crack or of a void, enclosed by the line mask,
        from a cell of the surface.
    """

    lines: np.ndarray
    cracks: np.ndarray
    dark: np.ndarray
