"""The crack skeleton as lines: ends, junctions, spurs, and gaps bridged along the cracks.

A one-pixel, 8-connected skeleton is read as a graph without building one. Once the
pixels that are not needed for its topology and have three neighbours or more are
removed (:func:`thin_junctions`; lookup tables over the 256 neighbourhoods), a pixel
with one neighbour is an end, with two a line, with three or more a junction. From
every end, a walk along the skeleton (always to the neighbour farthest from the end)
follows its branch, all ends at once.

- A *spur* is a branch from an end to a junction shorter than a given length: the
  skeleton of a bump on a crack (a pore or a speck touching it). Spurs are removed.
- A skeleton end inside an attached void (:func:`~beamparticle.imaging.clean.void_cores`)
  is the stub thinning leaves in a blob: removed up to the void's edge, so that a crack
  passing through the void keeps its path and a void beside a crack leaves nothing.
- A *gap*: a crack interrupted for a short length leaves two dangling ends facing each
  other. Each end longer than a spur is joined to the nearest skeleton pixel within a
  distance and within a cone around the branch's direction, by a straight line. An
  isotropic closing would also join voids and texture to the cracks; the cone only
  continues a crack the way it was going.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Branches",
    "thin_junctions",
    "neighbour_count",
    "trace_branches",
    "prune_spurs",
    "bridge_gaps",
]

#: passes of :func:`prune_spurs`: each removes one level of spurs on spurs
_PRUNING_PASSES = 3

#: the 8 neighbours of a pixel, clockwise from the top-left (row, col offsets)
_RING = np.array([(-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1)])


@functools.cache
def _simple_table() -> np.ndarray:
    """Whether the centre of each of the 256 neighbourhoods is a simple point.

    Removing a simple point changes no topology: its set neighbours form one
    8-connected group (ring positions touch when consecutive, or when both are edge
    neighbours, odd positions, two apart: N and E touch at a corner), and its unset
    neighbours one 4-connected group next to it (a run of consecutive ring positions
    holding an edge neighbour).
    """
    table = np.zeros(256, dtype=bool)
    for code in range(256):
        on = [k for k in range(8) if code >> k & 1]
        group = {k: k for k in on}

        def root(k, group=group):
            while group[k] != k:
                k = group[k]
            return k

        for i in on:
            for j in on:
                step = (j - i) % 8
                if step == 1 or (step == 2 and i % 2 == 1):
                    group[root(i)] = root(j)
        foreground = len({root(k) for k in on})
        off = [k for k in range(8) if not code >> k & 1]
        runs = [k for k in off if (k - 1) % 8 in on]  # where each run of unset positions starts
        background = 0
        for first in runs if len(off) < 8 else [0]:
            run, k = [], first
            while k in off and len(run) < 8:
                run.append(k)
                k = (k + 1) % 8
            background += any(position % 2 == 1 for position in run)
        table[code] = foreground == 1 and background == 1
    return table


# the number of bits set in each byte (np.bitwise_count needs numpy >= 2.0)
_BITS_SET = (
    np.unpackbits(np.arange(256, dtype=np.uint8)[:, None], axis=1).sum(axis=1).astype(np.uint8)
)


def _neighbour_codes(skeleton: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    padded = np.pad(skeleton, 1)
    code = np.zeros(rows.size, dtype=np.int32)
    for bit, (d_row, d_col) in enumerate(_RING):
        code |= padded[rows + 1 + d_row, cols + 1 + d_col].astype(np.int32) << bit
    return code


def thin_junctions(skeleton: np.ndarray) -> np.ndarray:
    """Return `skeleton` without the simple points that have three neighbours or more.

    Zhang-Suen thinning leaves staircase corners and small clusters at junctions:
    pixels with three neighbours or more that are not needed for the topology.
    Without them a pixel with one neighbour is an end, with two a line, with three or
    more a junction. Pixels two apart in rows and columns are never neighbours, so
    each of the four classes of ``(row % 2, col % 2)`` is thinned at once.
    """
    thinned = skeleton.copy()
    simple = _simple_table()
    # removals only lower the neighbour counts: the candidates are found once
    rows, cols = np.nonzero(neighbour_count(skeleton) >= 3)
    classes = [(rows % 2 == r) & (cols % 2 == c) for r in (0, 1) for c in (0, 1)]
    for _ in range(4):
        changed = False
        for chosen in classes:
            code = _neighbour_codes(thinned, rows[chosen], cols[chosen])
            count = _BITS_SET[code]
            remove = thinned[rows[chosen], cols[chosen]] & simple[code] & (count >= 3)
            thinned[rows[chosen][remove], cols[chosen][remove]] = False
            changed |= bool(remove.any())
        if not changed:
            break
    return thinned


def neighbour_count(skeleton: np.ndarray) -> np.ndarray:
    """Return the number of 8-neighbours of each pixel of `skeleton` (0 off the skeleton)."""
    rows, cols = np.nonzero(skeleton)
    count = np.zeros(skeleton.shape, dtype=np.uint8)
    code = _neighbour_codes(skeleton, rows, cols).astype(np.uint8)
    count[rows, cols] = _BITS_SET[code]
    return count


@dataclass(frozen=True)
class Branches:
    """The branches walked from the skeleton's ends (pixel coordinates).

    Attributes
    ----------
    ends : numpy.ndarray
        ``(n, 2)`` row and column of each end.
    path : numpy.ndarray
        ``(steps + 1, n, 2)`` pixels walked from each end (``path[0]`` is the end);
        once a walk stops, its last pixel repeats.
    length : numpy.ndarray
        ``(n,)`` steps walked before stopping.
    at_junction : numpy.ndarray
        ``(n,)`` whether the walk stopped on a junction (else at the step limit, or at
        another end).
    """

    ends: np.ndarray
    path: np.ndarray
    length: np.ndarray
    at_junction: np.ndarray

    @property
    def direction(self) -> np.ndarray:
        """``(n, 2)`` unit vector from the far end of each walk to its end (row, col)."""
        far = self.path[self.length, np.arange(self.length.size)]
        vector = (self.ends - far).astype(float)
        norm = np.linalg.norm(vector, axis=1, keepdims=True)
        return np.divide(vector, norm, out=np.zeros_like(vector), where=norm > 0)


def trace_branches(skeleton: np.ndarray, *, steps: int, branches=None) -> Branches:
    """Return the branches of `skeleton` walked from each end for at most `steps` pixels.

    Each walk moves to the skeleton neighbour farthest from its end, provided it is
    farther than the current pixel (so it never turns back), and stops on a junction.
    `branches` is :func:`neighbour_count` of `skeleton`, if already computed; the
    skeleton is expected thinned (:func:`thin_junctions`): one neighbour at an end,
    three or more at a junction.
    """
    branches = neighbour_count(skeleton) if branches is None else branches
    ends = np.argwhere(branches == 1)
    n = ends.shape[0]
    rows, cols = skeleton.shape
    path = np.empty((steps + 1, n, 2), dtype=np.int64)
    path[0] = ends
    position = ends.copy()
    length = np.zeros(n, dtype=np.int64)
    stopped = np.zeros(n, dtype=bool)
    at_junction = np.zeros(n, dtype=bool)
    for step in range(1, steps + 1):
        candidate = position[:, None, :] + _RING[None, :, :]
        inside = (
            (candidate[..., 0] >= 0)
            & (candidate[..., 0] < rows)
            & (candidate[..., 1] >= 0)
            & (candidate[..., 1] < cols)
        )
        clipped = np.clip(candidate, 0, [rows - 1, cols - 1])
        on = inside & skeleton[clipped[..., 0], clipped[..., 1]]
        reach = np.sum((candidate - ends[:, None, :]) ** 2, axis=2)
        current = np.sum((position - ends) ** 2, axis=1)
        reach = np.where(on & (reach > current[:, None]), reach, -1)
        best = np.argmax(reach, axis=1)
        moves = ~stopped & (reach[np.arange(n), best] > 0)
        position = np.where(moves[:, None], candidate[np.arange(n), best], position)
        length += moves
        at_junction |= moves & (branches[position[:, 0], position[:, 1]] >= 3)
        stopped |= ~moves | at_junction
        path[step] = position
    return Branches(ends=ends, path=path, length=length, at_junction=at_junction)


def prune_spurs(
    skeleton: np.ndarray,
    *,
    length: float,
    voids: np.ndarray | None = None,
    width: np.ndarray | None = None,
) -> np.ndarray:
    """Return `skeleton` without its spurs, its stubs in `voids` and its small pieces.

    Parameters
    ----------
    skeleton : numpy.ndarray
        ``(rows, cols)`` boolean one-pixel skeleton.
    length : float
        branches from an end to a junction shorter than this (px) are removed, the
        junction kept, and lone pieces of at most this many pixels (outside voids).
    voids : numpy.ndarray, optional
        ``(rows, cols)`` boolean mask of attached voids: the part of a branch from an
        end inside a void, up to the void's edge, is removed as well.
    width : numpy.ndarray, optional
        ``(rows, cols)`` width (px) of the mask the skeleton thins, at each pixel: a
        branch shorter than the width at its junction is a spur too (thinning leaves
        one on each bump of a wide crack's mask; a crack branching off is longer than
        the crack is wide).
    """
    steps = max(1, math.ceil(length))
    if voids is not None and voids.any():
        steps = max(steps, _largest_extent(voids))
    if width is not None and skeleton.any():
        steps = max(steps, math.ceil(float(width[skeleton].max())))
    pruned = skeleton.copy()
    # a stub through a chain of voids, or a spur on a spur, needs another pass
    for _ in range(_PRUNING_PASSES):
        walk = trace_branches(pruned, steps=steps)
        index = np.arange(steps + 1)[:, None]
        walked = (index >= 1) & (index <= walk.length[None, :])
        inside = np.zeros(walk.path.shape[:2], dtype=bool)
        if voids is not None:
            inside = voids[walk.path[..., 0], walk.path[..., 1]]
        # what crosses voids is no crack: a stub through voids is a spur
        outside = np.sum(walked & ~inside, axis=0)
        shortest = length
        if width is not None:
            junction = walk.path[walk.length, np.arange(walk.length.size)]
            shortest = np.maximum(length, width[junction[:, 0], junction[:, 1]])
        spur = walk.at_junction & (outside < shortest)
        remove = spur[None, :] & (index < walk.length[None, :])
        remove |= np.logical_and.accumulate(inside, axis=0) & (index <= walk.length[None, :])
        # a stub that is all inside a void ends on a junction there: keep it
        remove &= ~(walk.at_junction[None, :] & (index == walk.length[None, :]))
        pixels = walk.path[remove]
        if pixels.shape[0] == 0:
            break
        pruned[pixels[:, 0], pixels[:, 1]] = False
    return _without_small_pieces(pruned, length=length, voids=voids)


def _without_small_pieces(skeleton: np.ndarray, *, length: float, voids) -> np.ndarray:
    """Return `skeleton` without the pieces of at most `length` px outside `voids`.

    A lone piece that short is a speck, or the line thinning leaves between two voids
    that touch.
    """
    from skimage.measure import label

    pieces = label(skeleton, connectivity=2)
    crack = skeleton if voids is None else skeleton & ~voids
    size = np.bincount(pieces[crack], minlength=int(pieces.max()) + 1)
    small = size <= length
    small[0] = False
    return skeleton & ~small[pieces]


def _largest_extent(mask: np.ndarray) -> int:
    """Return the largest bounding-box side (px) of the 8-connected parts of `mask`."""
    from scipy import ndimage

    labels, _ = ndimage.label(mask, structure=np.ones((3, 3)))
    boxes = ndimage.find_objects(labels)
    return max(max(b[0].stop - b[0].start, b[1].stop - b[1].start) for b in boxes)


def bridge_gaps(
    skeleton: np.ndarray,
    *,
    reach: float,
    angle: float,
    min_branch: float,
    direction_length: float,
    edge: np.ndarray | None = None,
) -> tuple[np.ndarray, int, int]:
    """Return `skeleton` with its gaps bridged, the number of ends and of bridges drawn.

    Each end whose branch is at least `min_branch` px long (not a spur) is joined by a
    straight line to the nearest skeleton pixel at most `reach` px away and within
    `angle` degrees of the branch's direction (from its last `direction_length` px),
    not on its own branch. The image's frame counts as skeleton: a crack that stops
    short of the border goes on beyond it, and a crack across the image then cuts it
    in two regions. So do the pixels of `edge` (the edge of the specimen's face, where
    a crack runs out of it), if given.
    """
    from scipy.spatial import cKDTree

    walk = trace_branches(skeleton, steps=max(1, math.ceil(direction_length)))
    ends = walk.ends
    if ends.shape[0] == 0 or reach <= 0:
        return skeleton.copy(), int(ends.shape[0]), 0
    # the cracks go on beyond the image: its frame is a target too
    rows, cols = skeleton.shape
    frame = np.concatenate(
        [
            np.stack(np.meshgrid([0, rows - 1], np.arange(cols), indexing="ij"), -1).reshape(
                -1, 2
            ),
            np.stack(
                np.meshgrid(np.arange(1, rows - 1), [0, cols - 1], indexing="ij"), -1
            ).reshape(-1, 2),
        ]
    )
    if edge is not None:
        frame = np.concatenate([frame, np.argwhere(edge & ~skeleton)])
    lines = np.argwhere(skeleton)
    pixels = np.concatenate([lines, frame])
    pairs = cKDTree(ends).sparse_distance_matrix(cKDTree(pixels), reach, output_type="ndarray")
    end, target, distance = pairs["i"], pairs["j"], pairs["v"]
    offset = (pixels[target] - ends[end]) / np.maximum(distance, 1e-12)[:, None]
    facing = np.einsum("ij,ij->i", offset, walk.direction[end]) >= math.cos(math.radians(angle))
    # a branch may bend back into its own cone: its own pixels are not a target
    own = walk.path[:, end, 0] * cols + walk.path[:, end, 1]
    on_own_branch = np.any(own == (pixels[target, 0] * cols + pixels[target, 1]), axis=0)
    usable = (
        facing
        & ~on_own_branch
        & (walk.length[end] >= min(min_branch, walk.path.shape[0] - 1))
        # a neighbour is no gap, but a pixel between an end and the frame is one
        & ((distance > 1.5) | (target >= lines.shape[0]))
    )
    end, target, distance = end[usable], target[usable], distance[usable]
    order = np.lexsort((distance, end))
    first = order[np.r_[True, end[order][1:] != end[order][:-1]]] if order.size else order
    bridged = skeleton.copy()
    if first.size:
        start, stop = ends[end[first]], pixels[target[first]]
        samples = np.linspace(0.0, 1.0, math.ceil(2 * reach) + 2)
        line = start[:, None, :] + samples[None, :, None] * (stop - start)[:, None, :]
        line = np.rint(line).astype(np.int64).reshape(-1, 2)
        bridged[line[:, 0], line[:, 1]] = True
    return bridged, int(ends.shape[0]), int(first.size)
