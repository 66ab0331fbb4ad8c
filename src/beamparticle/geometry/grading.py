"""Graded node coordinates along one axis, for tensor-product quadrilateral meshes.

A tensor-product mesh is ``MeshQuad.init_tensor(x, y)`` of two increasing coordinate
lists; grading a direction means choosing its element sizes. Two laws are used:

:func:`geometric_sizes`
    sizes growing by a constant ratio away from a fine face (the drying mesh: the
    humidity gradient is steepest under a drying face and decays away from it);
:func:`linear_size`
    a size growing linearly with the distance from refined zones (the damage mesh:
    fine where a crack may form, coarse in the elastic rest of the beam).

Sizes become coordinates by :func:`coordinates_from_sizes` (a list of sizes laid end
to end) or by :func:`graded_lines` (a size function between fixed breakpoints, such
as plate edges, that must be mesh lines). :func:`mirrored` makes a list symmetric
about the middle of its interval, node for node.

Example
-------
>>> import numpy as np
>>> sizes = geometric_sizes(1.0, first=0.1, largest=0.3, growth=2.0)
>>> np.round(sizes, 4).tolist()
[0.0833, 0.1667, 0.25, 0.25, 0.25]
>>> float(coordinates_from_sizes(sizes, 1.0)[-1])
1.0
>>> graded_lines([0.0, 0.5, 1.0], lambda x: np.full_like(x, 0.25)).tolist()
[0.0, 0.25, 0.5, 0.75, 1.0]
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

__all__ = [
    "geometric_sizes",
    "linear_size",
    "coordinates_from_sizes",
    "graded_lines",
    "mirrored",
    "distinct_breakpoints",
]

#: samples per interval of the size integral in :func:`graded_lines`
_SAMPLES = 401


def geometric_sizes(length: float, *, first: float, largest: float, growth: float) -> np.ndarray:
    """Return element sizes (m) from a fine end: ``first``, times `growth` each, capped.

    The sizes grow geometrically from `first` by the ratio `growth` up to `largest`
    and fill `length`; the last one would overshoot it, so every size is scaled by the
    same factor (at most one element's worth), which keeps the ratio of neighbouring
    sizes at most `growth`.

    Parameters
    ----------
    length : float
        Length to fill (m).
    first : float
        Size of the element at the fine end (m), before the scaling.
    largest : float
        Largest size (m).
    growth : float
        Ratio of neighbouring sizes (-), at least 1.
    """
    sizes = []
    size, total = first, 0.0
    while total < length * (1 - 1e-12):
        sizes.append(min(size, largest))
        total += sizes[-1]
        size *= growth
    sizes = np.asarray(sizes)
    return sizes * (length / sizes.sum())


def linear_size(
    x: np.ndarray,
    centres: Sequence[float],
    *,
    fine: float,
    coarse: float,
    refined_width: float,
    growth: float,
) -> np.ndarray:
    """Return the element size (m) at `x`: `fine` near the `centres`, growing linearly.

    Within ``refined_width / 2`` of the nearest centre the size is `fine`; beyond, it
    grows by `growth` (m of size per m of distance) up to `coarse`.

    Parameters
    ----------
    x : numpy.ndarray
        Positions (m).
    centres : sequence of float
        Centres of the refined zones (m).
    fine, coarse : float
        Smallest and largest element sizes (m).
    refined_width : float
        Width of each refined zone (m).
    growth : float
        Growth of the size with the distance beyond a zone (-).
    """
    distance = np.min(np.abs(np.subtract.outer(x, np.asarray(centres))), axis=-1)
    outside = np.maximum(distance - refined_width / 2, 0.0)
    return np.minimum(fine + growth * outside, coarse)


def coordinates_from_sizes(sizes: np.ndarray, length: float) -> np.ndarray:
    """Return the node coordinates ``0, s_0, s_0 + s_1, ...`` ending exactly at `length`."""
    coordinates = np.concatenate([[0.0], np.cumsum(sizes)])
    coordinates[-1] = length
    return coordinates


def distinct_breakpoints(breakpoints: Sequence[float]) -> np.ndarray:
    """Return the sorted `breakpoints`, those that differ by round-off counted once.

    Round-off is a difference below 1e-9 of the whole range (a support mirrored about
    mid-length lands a few ulps from the original).
    """
    points = np.unique(np.asarray(breakpoints, dtype=float))
    tolerance = 1e-9 * (points[-1] - points[0])
    return points[np.concatenate([[True], np.diff(points) > tolerance])]


def graded_lines(breakpoints: Sequence[float], size: Callable[[np.ndarray], np.ndarray]):
    """Return sorted mesh line positions through `breakpoints` with spacing ``size(x)``.

    Each interval between consecutive breakpoints gets ``ceil(int dx / size)`` pieces
    placed at equal increments of ``int dx / size`` (so the spacing follows `size`);
    the integral is the trapezoidal rule on 401 samples of the interval. No spacing is
    larger than the largest size within one sample of its ends. Where the size has a
    kink inside a sample (a zone's edge) and a piece spans only a few samples, a spacing
    may exceed the size at its own ends: by 1.2 % at two samples per piece. Positions
    are those of the sampled integral, not of the exact one (with 4,001 samples the FE
    meshes' lines move by up to 5 % of a 1 mm element in their graded zones).

    Parameters
    ----------
    breakpoints : sequence of float
        Positions that must be mesh lines (m), in any order; the first and last are
        the ends.
    size : callable
        ``size(x) -> sizes`` (m) at an array of positions.
    """
    points = distinct_breakpoints(breakpoints)
    lines = [points[:1]]
    for start, end in zip(points[:-1], points[1:], strict=True):
        samples = np.linspace(start, end, _SAMPLES)
        density = 1.0 / size(samples)
        stretched = np.concatenate(
            [[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(samples))]
        )
        pieces = max(1, int(np.ceil(stretched[-1] - 1e-6)))
        targets = np.linspace(0.0, stretched[-1], pieces + 1)[1:-1]
        lines.append(np.interp(targets, stretched, samples))
        lines.append([end])
    return np.concatenate(lines)


def mirrored(upper: np.ndarray, length: float) -> np.ndarray:
    """Return the coordinates ``length - upper`` in increasing order (the mirror image).

    `upper` is the upper half of a list on ``[0, length]``; the mirror image is its
    lower half, so that ``concatenate([mirrored(upper, length), upper])`` is symmetric
    about ``length / 2`` node for node.
    """
    return length - upper[::-1]
