"""Lengths and areas given either in metres or in pixels.

Options of the image pipeline (a closing radius, a Sauvola window, a speck area) are
physical sizes, but image artefacts (noise specks, one-pixel gaps) are pixel sized. So
each such option is either a float in SI units (m for a length, m² for an area) or
:class:`Pixels` (px, or px² for an area), and is converted once, at the public
boundary, by :func:`in_pixels`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from beamparticle.errors import InputError

__all__ = ["Pixels", "Size", "in_pixels", "parse_size", "describe_size", "SIZES"]


@dataclass(frozen=True)
class Pixels:
    """A size counted in pixels: px for a length, px² for an area."""

    value: float

    def __str__(self) -> str:
        return f"{self.value:g}px"


#: a length (m) or an area (m²) as a float, or a size in pixels
Size = float | Pixels

_PIXELS = re.compile(r"^\s*([-+0-9.eE]+)\s*(px|px2)\s*$")
_METRES = re.compile(r"^\s*([-+0-9.eE]+)\s*(m|m2)?\s*$")


def in_pixels(size: Size, pixel_size: float, *, key: str, power: int = 1) -> float:
    """Return `size` in pixels (px if `power` is 1, px² if 2); must be non-negative.

    Parameters
    ----------
    size : float or Pixels
        float in m (``power=1``) or m² (``power=2``), or :class:`Pixels`.
    pixel_size : float
        side of one pixel (m).
    key : str
        the option named in the error raised for a negative or non-finite size.
    """
    value = size.value if isinstance(size, Pixels) else float(size) / pixel_size**power
    if not math.isfinite(value) or value < 0:
        raise InputError(f"expected a non-negative finite size, got {size}", key=key)
    return value


def parse_size(text: str, *, key: str) -> Size:
    """Return the size written as ``"3px"`` (pixels; ``px2`` for an area) or in SI units.

    SI sizes are plain numbers with an optional unit: ``"1.5e-4"``, ``"1.5e-4m"``,
    ``"2e-8m2"``.
    """
    for pattern, kind in ((_PIXELS, Pixels), (_METRES, float)):
        match = pattern.match(text)
        if match:
            try:
                number = float(match.group(1))
            except ValueError:
                break
            return kind(number)
    raise InputError(
        f"expected a size in m (like 1.5e-4) or in pixels (like 3px), got {text!r}", key=key
    )


def describe_size(size: Size, *, power: int = 1) -> str:
    """Return `size` as text with its unit (``"3px"``, ``"0.00015 m"``)."""
    if isinstance(size, Pixels):
        return f"{size.value:g}px" if power == 1 else f"{size.value:g}px2"
    return f"{size:g} m" if power == 1 else f"{size:g} m2"


#: the sizes of the pipeline's options: name and power (1: a length, 2: an area)
SIZES = (
    ("speck_area", 2),
    ("hole_area", 2),
    ("void_diameter", 1),
    ("closing_radius", 1),
    ("min_crack_length", 1),
    ("spur_length", 1),
    ("bridge_length", 1),
    ("min_region_area", 2),
)
