"""Regions: the cells enclosed by cracks, labelled and measured in physical units.

Image coordinates: pixel ``(row, col)`` has its centre at ``x = (col + 1/2) dx``,
``y = (rows - row - 1/2) dx`` from the bottom-left corner of the image (y up, as in
the specimen), ``dx`` the pixel size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Regions", "measure_regions"]


@dataclass(frozen=True)
class Regions:
    """The closed regions kept for statistics, one entry per region (SI units).

    Attributes
    ----------
    labels : ndarray
        ``(rows, cols)`` int32 image: ``label[i]`` on the pixels of region ``i``, 0 on
        the pixels of dropped regions and on unassigned crack pixels.
    label, area, perimeter, centroid_x, centroid_y : ndarray
        ``(n,)`` arrays: region label, area (m²), perimeter (m), centroid (m).
    bbox_width, bbox_height : ndarray
        ``(n,)`` sides of each region's bounding box (m).
    n_border, n_small : int
        numbers of regions dropped because the image border (or the face's edge) cuts
        them, and because they are smaller than the minimum area or narrower than the
        minimum width.
    pixel_size : float
        side of a pixel (m).
    boundary_share : float
        share of the skeleton's pixels that lie between two distinct regions (kept or
        not): the crack lines that bound cells or cross the image, not dangling
        ones; 1 for an empty skeleton.
    """

    labels: np.ndarray
    label: np.ndarray
    area: np.ndarray
    perimeter: np.ndarray
    centroid_x: np.ndarray
    centroid_y: np.ndarray
    bbox_width: np.ndarray
    bbox_height: np.ndarray
    n_border: int
    n_small: int
    pixel_size: float
    boundary_share: float = 1.0

    @property
    def count(self) -> int:
        return int(self.label.size)

    @property
    def equivalent_radius(self) -> np.ndarray:
        """Radius of the disk of the same area, ``sqrt(area / pi)`` (m)."""
        return np.sqrt(self.area / np.pi)

    def columns(self) -> dict[str, np.ndarray]:
        """Return the table written to ``regions.csv``: one row per region."""
        return {
            "label": self.label,
            "area_m2": self.area,
            "equivalent_radius_m": self.equivalent_radius,
            "perimeter_m": self.perimeter,
            "centroid_x_m": self.centroid_x,
            "centroid_y_m": self.centroid_y,
        }


def _surface_labels_with_cracks(skeleton: np.ndarray):
    """Label the 4-connected surface regions of `skeleton` and share its pixels out.

    Returns ``(inner, grown, shares, between)``: ``inner`` labels the surface pixels only;
    ``shares[i]`` is the crack area (px²) given to region ``i``: each skeleton pixel
    is shared equally between the distinct regions among its 4 neighbours, so that
    the regions tile the image up to the crack centre lines (their areas are those
    of the polygons the cracks draw, not less by half a crack per side) whatever
    the orientation. ``grown`` also gives each skeleton pixel to one of them (the
    largest label), for drawing and for perimeters. ``between`` counts the skeleton
    pixels with two distinct regions or more among their 4 neighbours.
    """
    from skimage.measure import label

    inner = label(~skeleton, connectivity=1).astype(np.int32, copy=False)
    rows, cols = np.nonzero(skeleton)
    padded = np.pad(inner, 1)
    neighbours = np.sort(
        np.stack(
            [
                padded[rows, cols + 1],
                padded[rows + 2, cols + 1],
                padded[rows + 1, cols],
                padded[rows + 1, cols + 2],
            ]
        ),
        axis=0,
    )
    distinct = neighbours > 0
    distinct[1:] &= neighbours[1:] != neighbours[:-1]
    count = distinct.sum(axis=0)
    weight = np.divide(distinct, count, out=np.zeros(distinct.shape), where=count > 0)
    shares = np.bincount(neighbours.ravel(), weights=weight.ravel(), minlength=inner.max() + 1)
    grown = inner.copy()
    grown[rows, cols] = neighbours[-1]
    return inner, grown, shares, int(np.count_nonzero(count >= 2))


def measure_regions(
    skeleton: np.ndarray,
    *,
    pixel_size: float,
    min_area: float,
    min_width: float = 0.0,
    outside: np.ndarray | None = None,
    dark: np.ndarray | None = None,
) -> Regions:
    """Return the regions enclosed by the one-pixel crack `skeleton`, measured in SI units.

    Regions touching the image border or the pixels `outside` the specimen's face (cut
    by them: their size is unknown) are dropped, and so are regions of fewer than
    `min_area` pixels or no wider than `min_width` px (twice their largest distance to
    the skeleton, less a pixel: a loop the skeleton makes around a kink or a pore of
    a crack, no cell), and regions most of whose pixels are `dark` (a void, or the inside
    of a wide crack, that the skeleton outlines).

    Parameters
    ----------
    skeleton : ndarray
        ``(rows, cols)`` boolean, 8-connected one-pixel crack lines.
    pixel_size : float
        side of a pixel (m).
    min_area : float
        smallest region kept (px², crack pixels included).
    min_width : float, optional
        regions at most this wide (px) are dropped with the small ones.
    outside : ndarray, optional
        ``(rows, cols)`` boolean mask of the pixels that are not the face.
    dark : ndarray, optional
        ``(rows, cols)`` boolean mask of the pixels darker than the surface.
    """
    from skimage.measure import regionprops_table

    inner, grown, shares, between = _surface_labels_with_cracks(skeleton)
    n_labels = int(inner.max())
    border = np.unique(np.concatenate([inner[0], inner[-1], inner[:, 0], inner[:, -1]]))
    on_border = np.zeros(n_labels + 1, dtype=bool)
    on_border[border] = True
    if outside is not None:
        on_border[inner[outside]] = True
    on_border[0] = False
    pixel_area = np.bincount(inner.ravel(), minlength=n_labels + 1) + shares
    pixel_area[0] = 0.0
    small = (pixel_area < min_area) & ~on_border
    if dark is not None and n_labels:
        surface = inner > 0
        darkness = np.bincount(inner[surface], weights=dark[surface], minlength=n_labels + 1)
        small |= (darkness > 0.5 * np.maximum(pixel_area - shares, 1)) & ~on_border
    candidate = ~on_border & ~small
    candidate[0] = False
    if min_width > 0 and candidate.any():
        from beamparticle.imaging.clean import widest_inside

        # a region's edge is the skeleton around it: its distance to the skeleton
        width = 2 * widest_inside(candidate[inner], inner, n_labels) - 1
        small |= candidate & (width <= min_width)
    keep = ~on_border & ~small
    keep[0] = False
    kept = np.flatnonzero(keep)
    renumber = np.zeros(n_labels + 1, dtype=np.int32)
    renumber[kept] = np.arange(1, kept.size + 1, dtype=np.int32)
    labels = renumber[grown]

    table = regionprops_table(
        labels, properties=("label", "area", "perimeter", "centroid", "bbox")
    )
    rows = labels.shape[0]
    dx = pixel_size
    n_lines = int(np.count_nonzero(skeleton))
    return Regions(
        labels=labels,
        label=np.asarray(table["label"], dtype=np.int64),
        area=pixel_area[kept] * dx**2,
        perimeter=np.asarray(table["perimeter"], dtype=float) * dx,
        centroid_x=(np.asarray(table["centroid-1"], dtype=float) + 0.5) * dx,
        centroid_y=(rows - np.asarray(table["centroid-0"], dtype=float) - 0.5) * dx,
        bbox_width=(table["bbox-3"] - table["bbox-1"]).astype(float) * dx,
        bbox_height=(table["bbox-2"] - table["bbox-0"]).astype(float) * dx,
        n_border=int(on_border.sum()),
        n_small=int(small[1:].sum()),
        pixel_size=dx,
        boundary_share=between / n_lines if n_lines else 1.0,
    )
