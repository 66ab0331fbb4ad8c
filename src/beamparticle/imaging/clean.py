"""Cleaning a crack mask: specks, holes, voids, short fragments, gaps, and the skeleton.

Connectivity follows the usual digital-topology pairing: cracks are 8-connected
(a diagonal line of pixels is one crack), the surface between them 4-connected, so
that a one-pixel 8-connected skeleton separates the regions it encloses.

Air voids are dark round spots that are not cracks: they are told apart by shape, not
by size alone. A component of the mask that is compact (its fill at least
:data:`VOID_FILL`, eccentricity at most :data:`VOID_ECCENTRICITY`; see
:func:`shape_measures`) and no larger
than the largest void is a void, and a part of the mask that holds only voids is
removed (:func:`remove_voids`); a void touching a crack
stays in the mask, and its *core* (the part thicker than any crack, compact) marks
where the skeleton's stubs are pruned (:func:`void_cores`), so that a crack passing
through a void keeps its path.

What the ridge filter finds is told from cracks by shape, before any gap is bridged:

- a hole of the line mask that is no wider than the widest crack, or mostly dark, is
  the inside of a wide crack whose two edges the filter found, or of a void it
  outlined: filled (:func:`fill_enclosed`), so that a wide crack thins to one line;
- a part of the line mask thicker than twice the widest crack is no crack: a void, an
  inclusion's filled outline, a flooded patch (:func:`thick_parts`);
- a connected part of the rest that spans less than a crack's least length is a
  texture fragment, an outline or a speck (:func:`remove_short`): texture gives short
  fragments, cracks long connected paths. Thick parts stay only where a crack runs
  into them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from beamparticle.errors import InputError

__all__ = [
    "VOID_FILL",
    "shape_measures",
    "VOID_ECCENTRICITY",
    "remove_specks",
    "fill_small_holes",
    "remove_voids",
    "void_cores",
    "close_gaps",
    "skeleton",
    "fill_enclosed",
    "thick_parts",
    "disk_footprint",
    "erode",
    "dilate",
    "label_maximum",
    "widest_inside",
    "remove_short",
    "Fragments",
]

#: least fill (area over that of the ellipse of the same second moments) of a void: a
#: disk has 1, a crack piece bent at a junction or a curved one much less
VOID_FILL = 0.8
#: largest eccentricity of a void's equivalent ellipse: 0.9 is an aspect ratio of 2.3
VOID_ECCENTRICITY = 0.9


def remove_specks(cracks: np.ndarray, *, max_area: float) -> np.ndarray:
    """Return `cracks` without its 8-connected components of at most `max_area` pixels."""
    from skimage.morphology import remove_small_objects

    if max_area < 1:
        return cracks.copy()
    return remove_small_objects(cracks, max_size=int(max_area), connectivity=2)


def fill_small_holes(cracks: np.ndarray, *, max_area: float) -> np.ndarray:
    """Return `cracks` with its 4-connected holes of at most `max_area` pixels filled.

    Holes are surface pixels enclosed by crack pixels: light spots inside a wide
    crack, or cells too small to be measured.
    """
    from skimage.morphology import remove_small_holes

    if max_area < 1:
        return cracks.copy()
    return remove_small_holes(cracks, max_size=int(max_area), connectivity=1)


def shape_measures(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the area (px²), eccentricity and ellipse fill of each label of `labels`.

    Index ``i`` is label ``i`` (0, the background, included). The eccentricity is
    scikit-image's (``regionprops``: that of the ellipse of the same second moments);
    the *fill* is the area over that ellipse's (1 for a disk, less for a bent or
    hollow shape), a vectorised stand-in for the solidity: ``regionprops`` computes
    one convex hull per region, 3 s for the 6000 spots of a 16 Mpx photograph.
    """
    rows, cols = np.nonzero(labels)
    which = labels[rows, cols]
    n = int(labels.max()) + 1
    area = np.bincount(which, minlength=n).astype(float)
    safe = np.maximum(area, 1.0)
    mean_row = np.bincount(which, rows, minlength=n) / safe
    mean_col = np.bincount(which, cols, minlength=n) / safe
    d_row, d_col = rows - mean_row[which], cols - mean_col[which]
    # a pixel is a unit square: its own second moment is 1/12 along each axis
    var_row = np.bincount(which, d_row * d_row, minlength=n) / safe + 1 / 12
    var_col = np.bincount(which, d_col * d_col, minlength=n) / safe + 1 / 12
    cov = np.bincount(which, d_row * d_col, minlength=n) / safe
    half_sum = (var_row + var_col) / 2
    spread = np.sqrt(((var_row - var_col) / 2) ** 2 + cov**2)
    major, minor = half_sum + spread, np.maximum(half_sum - spread, 0.0)
    eccentricity = np.sqrt(1 - np.divide(minor, major, out=np.ones(n), where=major > 0))
    fill = area / (4 * np.pi * np.sqrt(major * minor) + 1e-300)
    return area, eccentricity, fill


def _compact(labels: np.ndarray, *, max_area: float) -> np.ndarray:
    """Return the labels of `labels` whose regions are void-shaped and at most `max_area` px."""
    area, eccentricity, fill = shape_measures(labels)
    compact = (
        (area > 0) & (area <= max_area) & (fill >= VOID_FILL) & (eccentricity <= VOID_ECCENTRICITY)
    )
    compact[0] = False
    return np.flatnonzero(compact)


def remove_voids(lines: np.ndarray, cracks: np.ndarray, *, max_area: float) -> np.ndarray:
    """Return the line mask `lines` without its parts that hold only voids.

    Voids are the compact 8-connected components of the crack pixels `cracks` of at
    most `max_area` px (a crack, even a short one, is elongated); a part of `lines`
    (a component) whose crack pixels are all voids is removed: a lone void, or two
    that the wider line mask joins.
    """
    from skimage.measure import label

    if max_area < 1:
        return lines.copy()
    spots = label(cracks, connectivity=2)
    void = np.zeros(int(spots.max()) + 1, dtype=bool)
    void[_compact(spots, max_area=max_area)] = True
    parts = label(lines, connectivity=2)
    holds_crack = np.zeros(int(parts.max()) + 1, dtype=bool)
    holds_crack[parts[cracks & ~void[spots]]] = True
    return lines & holds_crack[parts]


def void_cores(
    cracks: np.ndarray, lines: np.ndarray, *, within: np.ndarray, max_area: float
) -> np.ndarray:
    """Return the mask of the voids that touch the cracks, within the line mask `within`.

    A void core is a compact part of the crack pixels `cracks` (the core of a void of
    at most `max_area` px) thicker than the cracks: what is left of them eroded by a
    disk of 1.5 times their mean half width (crack pixels over twice the skeleton
    `lines`' pixels), which a junction of three cracks (1.15 times) is not. The void
    is its core dilated by that disk and a pixel, within `within` (the mask whose
    skeleton `lines` is, which may be wider than the crack pixels). A bulge of a
    crack may pass for a small void: only the skeleton's ends are pruned in voids,
    never a line through them.
    """
    from skimage.measure import label

    if max_area < 1 or not lines.any():
        return np.zeros(cracks.shape, dtype=bool)
    half_width = np.count_nonzero(cracks) / (2 * np.count_nonzero(lines))
    radius = max(1, round(1.5 * half_width))
    cores = label(erode(cracks, radius), connectivity=2)
    # the core of the largest void is that disk less the erosion's radius
    largest_core = np.pi * max(np.sqrt(max_area / np.pi) - radius, 0.0) ** 2
    compact = np.zeros(int(cores.max()) + 1, dtype=bool)
    compact[_compact(cores, max_area=largest_core)] = True
    if not compact.any():
        return np.zeros(cracks.shape, dtype=bool)
    return dilate(compact[cores], radius + 1) & within


def disk_footprint(radius: float) -> np.ndarray:
    """Return the pixels ``x² + y² <= radius²`` around a centre (`radius` in px, any real)."""
    reach = math.floor(radius)
    y, x = np.ogrid[-reach : reach + 1, -reach : reach + 1]
    return x * x + y * y <= radius * radius


def erode(mask: np.ndarray, radius: float) -> np.ndarray:
    """Return the erosion of `mask` by the disk of `radius` px (:func:`disk_footprint`).

    Beyond the image is taken as mask: a crack at the border is not eroded from it.
    ``scipy.ndimage.binary_erosion`` with the disk, ten times faster on a sparse mask
    of 20 Mpx than the Euclidean distance transform.
    """
    from scipy import ndimage

    return ndimage.binary_erosion(mask, structure=disk_footprint(radius), border_value=1)


def dilate(mask: np.ndarray, radius: float) -> np.ndarray:
    """Return the dilation of `mask` by the disk of `radius` px (see :func:`erode`).

    A whole radius uses scikit-image's exact decomposition of the disk into crosses
    (three times faster on a sparse mask of 20 Mpx than ``scipy.ndimage``'s dilation,
    which erodes the complement), any other the disk itself.
    """
    from scipy import ndimage

    if not mask.any():
        return mask.copy()
    if float(radius).is_integer() and radius >= 1:
        from skimage.morphology import dilation, disk

        return dilation(mask, disk(int(radius), decomposition="crosses"))
    return ndimage.binary_dilation(mask, structure=disk_footprint(radius))


def close_gaps(cracks: np.ndarray, *, radius: int) -> np.ndarray:
    """Return the morphological closing of `cracks` by a disk of `radius` pixels.

    Dilation then erosion bridges the gaps of a crack shorter than about twice the
    radius, so that cracks form closed contours; the crack width is otherwise kept.
    The closing is applied to the crack mask, not to its skeleton: a disk rolls
    through the gap of a one-pixel line (the closing of a thin line leaves its gaps
    open), not through that of a crack a few pixels wide.
    """
    from skimage.morphology import closing, disk

    if radius < 0:
        raise InputError(f"expected a non-negative radius, got {radius}", key="closing_radius")
    if radius == 0:
        return cracks.copy()
    if 2 * radius + 1 > min(cracks.shape):
        raise InputError(
            f"expected a closing disk smaller than the image ({min(cracks.shape)} px), "
            f"got a radius of {radius} px",
            key="closing_radius",
        )
    # "crosses" is an exact decomposition of the disk, faster than the disk itself;
    # "ignore" lets the border neither create nor erase cracks
    return closing(cracks, disk(radius, decomposition="crosses"), mode="ignore")


def skeleton(cracks: np.ndarray) -> np.ndarray:
    """Return the one-pixel wide, 8-connected skeleton of `cracks` (Zhang-Suen thinning).

    Thinning keeps the topology: every closed contour of cracks stays closed.
    """
    from skimage.morphology import skeletonize

    return skeletonize(cracks)


def fill_enclosed(
    lines: np.ndarray, *, dark: np.ndarray, max_area: float, max_width: float
) -> np.ndarray:
    """Return `lines` with the holes that belong to a crack or a void filled.

    A hole (a 4-connected part of the surface enclosed by the 8-connected line mask)
    is filled if it has at most `max_area` px, or if it is no wider than `max_width` px
    (twice its largest distance to the mask, less a pixel: the inside of a crack wider
    than the filter's scales, between the two edges it found). Any part of the surface,
    enclosed or reaching the border, is filled if most of its pixels are `dark` (the
    inside of a void, or of a network of cracks wider than the filter's scales, which
    runs out of the image). A cell between cracks is wider and not dark.
    """
    from scipy import ndimage

    surface = ~lines
    labels, count = ndimage.label(surface)
    if count == 0:
        return lines.copy()
    which = labels[surface]
    area = np.bincount(which, minlength=count + 1)
    darkness = np.bincount(which, weights=dark[surface], minlength=count + 1) / np.maximum(area, 1)
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    enclosed = np.ones(count + 1, dtype=bool)
    enclosed[border] = False
    fill = (enclosed & (area <= max_area)) | (darkness > 0.5)
    fill[0] = False
    enclosed[0] = False
    undecided = enclosed & ~fill
    if undecided.any():
        fill |= undecided & (2 * widest_inside(undecided[labels], labels, count) - 1 <= max_width)
    return lines | fill[labels]


def widest_inside(parts: np.ndarray, labels: np.ndarray, count: int) -> np.ndarray:
    """Return, for each label 0..`count`, the largest distance (px) from its pixels to its edge.

    `parts` is the mask of the labelled pixels to measure (labels elsewhere get 0); the
    distance is to the nearest pixel off `parts` (its Euclidean distance transform),
    computed on the bounding box of `parts` and a pixel around it only: the edge of
    each part lies there.
    """
    from scipy import ndimage

    rows, cols = np.nonzero(parts)
    box = (
        slice(max(rows.min() - 1, 0), rows.max() + 2),
        slice(max(cols.min() - 1, 0), cols.max() + 2),
    )
    inside = parts[box]
    distance = ndimage.distance_transform_edt(inside)[inside]
    return label_maximum(distance, labels[box][inside], count)


def label_maximum(values: np.ndarray, labels: np.ndarray, count: int) -> np.ndarray:
    """Return the largest of `values` for each label 0..`count` of `labels` (0 where none).

    `values` and `labels` are flat arrays of the same length (the pixels of the
    labelled parts): one sort-free pass, faster than ``scipy.ndimage.maximum`` over
    thousands of labels.
    """
    largest = np.zeros(count + 1)
    np.maximum.at(largest, labels, values)
    return largest


def thick_parts(lines: np.ndarray, *, width: float) -> np.ndarray:
    """Return the parts of `lines` thicker than `width` px: the opening by a disk of that diameter.

    A crack's line mask is at most about as wide as the widest crack; what a disk of
    twice that width (diameter `width`) fits in is a void, a filled outline or a
    flooded patch. Thickness is a coarse measure: the opening is done on the mask
    reduced by blocks of an eighth of `width` (a block is in the mask if most of its
    pixels are), and the result brought back to the mask's pixels.
    """
    block = max(1, int(width // 8))
    radius = width / 2 / block
    reduced = _block_majority(lines, block)
    if 2 * math.ceil(radius) + 1 > min(reduced.shape):
        return np.zeros(lines.shape, dtype=bool)
    opened = dilate(erode(reduced, radius), radius)
    full = np.repeat(np.repeat(opened, block, axis=0), block, axis=1)
    return full[: lines.shape[0], : lines.shape[1]] & lines


def _block_majority(mask: np.ndarray, block: int) -> np.ndarray:
    """Return `mask` reduced by `block` x `block` blocks: True where most pixels are."""
    if block == 1:
        return mask
    rows, cols = mask.shape
    padded = np.pad(mask, ((0, -rows % block), (0, -cols % block)))
    blocks = padded.reshape(padded.shape[0] // block, block, padded.shape[1] // block, block)
    return blocks.sum(axis=(1, 3), dtype=np.int32) * 2 > block * block


def _extents(labels: np.ndarray) -> np.ndarray:
    """Return the bounding-box diagonal (px) of each label 1.. of `labels`."""
    from scipy import ndimage

    sides = np.array(
        [
            (box[0].stop - box[0].start, box[1].stop - box[1].start)
            for box in ndimage.find_objects(labels)
        ]
        or np.zeros((0, 2)),
        dtype=float,
    ).reshape(-1, 2)
    return np.hypot(sides[:, 0], sides[:, 1])


@dataclass(frozen=True)
class Fragments:
    """What :func:`remove_short` kept of a line mask, and what it dropped.

    Attributes
    ----------
    lines : ndarray
        the line mask kept: the long parts and the thick parts they run into.
    thick : ndarray
        the thick parts kept (voids on a crack's path), within `lines`.
    removed_extent : ndarray
        ``(n,)`` extents (bounding-box diagonals, px) of the parts removed as too short
        (texture fragments, outlines, specks): the scale of the texture as the filter
        saw it.
    """

    lines: np.ndarray
    thick: np.ndarray
    removed_extent: np.ndarray

    @property
    def n_removed(self) -> int:
        """Number of parts removed as too short."""
        return int(self.removed_extent.size)


def remove_short(lines: np.ndarray, *, thick: np.ndarray, min_length: float) -> Fragments:
    """Return the parts of `lines` that span at least `min_length` px, and their voids.

    The 8-connected parts of `lines` outside the `thick` parts are measured by the
    diagonal of their bounding box (a crack's extent, whatever its wiggles; a ring or
    a curled fragment spans little); those shorter than `min_length` are removed. A
    thick part that is not compact (:func:`shape_measures`: less than
    :data:`VOID_FILL` of its ellipse filled, or more eccentric than
    :data:`VOID_ECCENTRICITY`) and spans at least `min_length` is a crack wider than
    the widest expected (a mud crack), kept as line; the other thick parts are voids,
    kept where they touch a part kept (a crack through a void), so that the skeleton
    keeps the crack's path.
    """
    from scipy import ndimage

    eight = np.ones((3, 3), dtype=bool)
    blobs, n_blobs = ndimage.label(thick, structure=eight)
    _, eccentricity, fill = shape_measures(blobs)
    wide_crack = np.zeros(n_blobs + 1, dtype=bool)
    wide_crack[1:] = (_extents(blobs) >= min_length) & (
        (fill[1:] < VOID_FILL) | (eccentricity[1:] > VOID_ECCENTRICITY)
    )
    # a wide crack's thick stretches belong to it: its thin stretches are measured with them
    thin = (lines & ~thick) | wide_crack[blobs]
    labels, count = ndimage.label(thin, structure=eight)
    extent = _extents(labels)
    long = np.zeros(count + 1, dtype=bool)
    long[1:] = extent >= min_length
    cracks = long[labels]
    touched = np.zeros(n_blobs + 1, dtype=bool)
    touched[blobs[ndimage.binary_dilation(cracks, structure=eight)]] = True
    touched[0] = False
    voids = touched[blobs] & ~wide_crack[blobs]
    return Fragments(lines=cracks | voids, thick=voids, removed_extent=extent[~long[1:]])
