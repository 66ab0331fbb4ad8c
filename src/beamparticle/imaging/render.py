"""Rendering crack segments (m) into a grey image, for the same pipeline as photographs.

A crack is a straight segment with an opening (its width, m); a polyline is a chain
of segments. Each segment is drawn as the set of points within half its width of it
(round ends, so that polylines join without notches), antialiased: a pixel's
darkness is the fraction of it the crack covers. Where cracks overlap the darkest
coverage wins.
"""

from __future__ import annotations

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging.units import Size, in_pixels

__all__ = ["render_cracks", "image_shape"]

#: longest piece (px) a segment is cut into; each piece is drawn in a small stencil
_PIECE_LENGTH = 8.0
#: pieces drawn at once (bounds the memory of the stencils)
_CHUNK = 4096


def image_shape(extent: tuple[float, float, float, float], pixel_size: float) -> tuple[int, int]:
    """Return ``(rows, cols)`` of the image covering `extent` ``(xmin, ymin, xmax, ymax)`` m."""
    xmin, ymin, xmax, ymax = (float(v) for v in extent)
    if not (np.isfinite([xmin, xmax, ymin, ymax]).all() and xmax > xmin and ymax > ymin):
        raise InputError(
            f"expected finite (xmin, ymin, xmax, ymax) with xmin < xmax, ymin < ymax, "
            f"got {tuple(extent)}",
            key="extent",
        )
    cols = round((xmax - xmin) / pixel_size)
    rows = round((ymax - ymin) / pixel_size)
    if min(rows, cols) < 1:
        raise InputError(
            f"expected an extent of at least one pixel ({pixel_size} m), got {tuple(extent)}",
            key="extent",
        )
    return rows, cols


def _check(segments, openings, pixel_size):
    segments = np.asarray(segments, dtype=float)
    openings = np.asarray(openings, dtype=float)
    if segments.ndim != 3 or segments.shape[1:] != (2, 2):
        raise InputError(
            f"expected segments of shape (n, 2, 2), got {segments.shape}", key="segments"
        )
    if openings.shape != (segments.shape[0],):
        raise InputError(
            f"expected one opening per segment ({segments.shape[0]},), got {openings.shape}",
            key="openings",
        )
    if not np.isfinite(segments).all():
        raise InputError("expected finite segment coordinates", key="segments")
    if not (np.isfinite(openings).all() and (openings >= 0).all()):
        raise InputError("expected non-negative finite openings", key="openings")
    if not (np.isfinite(pixel_size) and pixel_size > 0):
        raise InputError(f"expected a positive pixel size (m), got {pixel_size}", key="pixel_size")
    return segments, openings


def _pieces(start: np.ndarray, end: np.ndarray, width: np.ndarray):
    """Cut the segments ``start -> end`` (px) into pieces of at most _PIECE_LENGTH."""
    length = np.linalg.norm(end - start, axis=1)
    count = np.maximum(1, np.ceil(length / _PIECE_LENGTH)).astype(np.int64)
    owner = np.repeat(np.arange(start.shape[0]), count)
    first = np.cumsum(count) - count
    index = np.arange(owner.size) - first[owner]
    t0 = (index / count[owner])[:, None]
    t1 = ((index + 1) / count[owner])[:, None]
    direction = end[owner] - start[owner]
    return start[owner] + t0 * direction, start[owner] + t1 * direction, width[owner]


def _coverage(points: np.ndarray, a: np.ndarray, b: np.ndarray, width: np.ndarray):
    """Fraction of the unit pixels centred at `points` covered by bands of `width` on a-b.

    ``points`` is ``(m, s, 2)`` (s pixels per piece), ``a, b`` ``(m, 2)``, ``width`` ``(m,)``.
    Across the band, the overlap of the pixel ``[d - 1/2, d + 1/2]`` with the crack
    ``[-w/2, w/2]`` (d the distance to the segment), exact for axis-aligned cracks.
    """
    direction = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", direction, direction), 1e-300)
    relative = points - a[:, None, :]
    t = np.clip(np.einsum("isj,ij->is", relative, direction) / length2[:, None], 0.0, 1.0)
    nearest = a[:, None, :] + t[..., None] * direction[:, None, :]
    distance = np.linalg.norm(points - nearest, axis=2)
    half = width[:, None] / 2
    return np.clip(np.minimum(distance + half, 0.5) - np.maximum(distance - half, -0.5), 0.0, 1.0)


def render_cracks(
    segments: np.ndarray,
    openings: np.ndarray,
    *,
    pixel_size: float,
    extent: tuple[float, float, float, float],
    min_width: Size | None = None,
    surface: float = 0.8,
    crack: float = 0.2,
) -> np.ndarray:
    """Return a grey image (cracks dark on a light surface) of the crack `segments`.

    Parameters
    ----------
    segments : ndarray
        ``(n, 2, 2)`` end points ``[[x0, y0], [x1, y1]]`` of each crack segment (m).
    openings : ndarray
        ``(n,)`` crack opening of each segment, drawn as its width (m).
    pixel_size : float
        side of a pixel (m).
    extent : tuple of float
        ``(xmin, ymin, xmax, ymax)`` (m) of the area drawn (shapely's bounds order); the
        image has
        ``round((xmax - xmin) / pixel_size)`` columns, row 0 at ``ymax`` (top).
    min_width : float or Pixels, optional
        narrowest width drawn, m or :class:`~beamparticle.imaging.units.Pixels`;
        default one pixel, so that every segment shows (a lattice crack opening of
        a few µm is far below a 50 µm pixel).
    surface, crack : float, optional
        grey levels of the uncracked surface and of a pixel fully covered by crack.

    Returns
    -------
    ndarray
        ``(rows, cols)`` float array in [0, 1]; pixel ``(row, col)`` covers
        ``x in xmin + [col, col + 1] pixel_size``, ``y in ymax - [row + 1, row] pixel_size``,
        the same convention as :mod:`beamparticle.imaging.regions` when ``xmin = ymin = 0``.

    Examples
    --------
    >>> import numpy as np
    >>> cross = np.array([[[0.0, 5e-3], [10e-3, 5e-3]], [[5e-3, 0.0], [5e-3, 10e-3]]])
    >>> image = render_cracks(cross, [2e-4, 2e-4], pixel_size=1e-4, extent=(0, 0, 0.01, 0.01))
    >>> image.shape, round(float(image.min()), 6), round(float(image.max()), 6)
    ((100, 100), 0.2, 0.8)
    """
    segments, openings = _check(segments, openings, pixel_size)
    rows, cols = image_shape(extent, pixel_size)
    xmin, _, _, ymax = (float(v) for v in extent)
    narrowest = 1.0 if min_width is None else in_pixels(min_width, pixel_size, key="min_width")
    coverage = np.zeros(rows * cols)
    if segments.shape[0] > 0:
        # continuous pixel coordinates (column, row): pixel centres at integers + 1/2
        u = (segments[..., 0] - xmin) / pixel_size
        v = (ymax - segments[..., 1]) / pixel_size
        ends = np.stack([u, v], axis=-1)
        width = np.maximum(openings / pixel_size, narrowest)
        a, b, w = _pieces(ends[:, 0], ends[:, 1], width)
        order = np.argsort(w, kind="stable")  # chunks of similar width share a stencil size
        for begin in range(0, order.size, _CHUNK):
            chunk = order[begin : begin + _CHUNK]
            _draw(coverage, a[chunk], b[chunk], w[chunk], rows, cols)
    return surface - (surface - crack) * coverage.reshape(rows, cols)


def _draw(coverage, a, b, width, rows, cols) -> None:
    """Add the pieces a-b of `width` (px) to the flat `coverage` (maximum of coverages)."""
    half_side = int(np.ceil(_PIECE_LENGTH / 2 + width.max() / 2 + 1))
    offsets = np.arange(-half_side, half_side + 1)
    d_col, d_row = (g.ravel() for g in np.meshgrid(offsets, offsets))
    middle = np.floor((a + b) / 2).astype(np.int64)
    col = middle[:, 0, None] + d_col[None, :]
    row = middle[:, 1, None] + d_row[None, :]
    centres = np.stack([col + 0.5, row + 0.5], axis=-1)
    cover = _coverage(centres, a, b, width)
    inside = (cover > 0) & (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
    np.maximum.at(coverage, row[inside] * cols + col[inside], cover[inside])
