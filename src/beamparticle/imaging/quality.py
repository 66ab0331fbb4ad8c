"""Is the crack network found a crack network? Measures of its plausibility, and what to change.

A segmentation can go wrong without failing: texture binarised as crack gives a dense
mesh of false cracks, a flooded mask thins to a grid, noise gives scattered fragments,
and all still enclose "regions" whose statistics look confident. A drying-crack
network is a mesh of long lines closing cells several times larger than the smallest
region counted. :func:`network_quality` measures what the network found is, and each
measure out of the range of such networks is a :class:`QualityIssue` naming what to
change. An analysis with any issue is not trustworthy (``trustworthy: false`` in
``summary.json``), so that a script can tell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "MAX_CRACK_AREA_FRACTION",
    "MAX_LINE_FRACTION",
    "MAX_NEAR_MINIMUM",
    "MIN_BOUNDARY_SHARE",
    "MIN_SEGMENT_OVER_RADIUS",
    "NEAR_MINIMUM",
    "TEXTURE_CELL_FACTOR",
    "NetworkQuality",
    "QualityIssue",
    "network_quality",
]

#: crack area fractions above this are not a drying-crack pattern: the densest tested
#: (cells of 1 mm, cracks 70-150 µm) covers 19 % of the image at 50 µm per pixel
MAX_CRACK_AREA_FRACTION = 0.25
#: a line mask covering more of the face than this has flooded: texture or shading
#: taken for cracks, whose skeleton is a grid of false lines (the densest tested
#: network's line mask covers 37 %)
MAX_LINE_FRACTION = 0.5
#: below this share of the skeleton between two regions, most crack lines close no cell
MIN_BOUNDARY_SHARE = 0.5
#: a region is near the minimum when its equivalent radius is within this factor of
#: the smallest region's
NEAR_MINIMUM = 1.5
#: above this share of the regions near the minimum, the radii pile against the cut:
#: the regions are the texture's, not cells (a cell network's radii have a mode well
#: above the smallest region counted). Measured: 34 % for texture taken for cracks on a
#: slag surface, 6 % for a paint craquelure's cells
MAX_NEAR_MINIMUM = 0.2
#: a network whose crack lines between junctions and ends are on average shorter
#: than this fraction of the cells' mean radius is mostly short fragments (a cell
#: of radius r has sides of about r)
MIN_SEGMENT_OVER_RADIUS = 0.3
#: cells whose median diameter is under this factor times the median extent of the
#: texture fragments removed (when these outnumber the cells) are the texture's size
TEXTURE_CELL_FACTOR = 2.0


@dataclass(frozen=True)
class QualityIssue:
    """One measure out of the range of a crack network.

    Attributes
    ----------
    code : str
        a fixed name for scripts: ``crack_area``, ``flooded``, ``fragments``,
        ``open_lines``, ``radii_at_minimum``, ``short_segments``,
        ``texture_sized_cells``.
    message : str
        what was measured, against what.
    advice : str
        what to change.
    """

    code: str
    message: str
    advice: str

    def __str__(self) -> str:
        return f"{self.message}: {self.advice}"


@dataclass(frozen=True)
class NetworkQuality:
    """Measures of the crack network found, and the issues they raise.

    Attributes
    ----------
    crack_area_fraction : float
        crack pixels over the face's pixels.
    line_fraction : float
        line mask (after cleaning and closing) over the face's pixels.
    dangling_end_density : float
        skeleton ends (after spur pruning and gap bridging) per unit area (1/m²).
    ends_per_junction : float
        skeleton ends over junctions: 0 for a closed network of cells, above 1 for a
        tree of fragments (inf with ends and no junction, 0 without either).
    boundary_share : float
        share of the skeleton between two distinct regions: the crack lines that
        bound a cell or cross the image.
    mean_segment_length : float
        mean length (m) of the crack lines between junctions and ends.
    near_minimum_share : float
        share of the regions whose radius is within :data:`NEAR_MINIMUM` of the
        smallest region's (0 without regions).
    fragments_removed : int
        parts of the line mask removed as shorter than a crack.
    texture_scale : float or None
        median extent (m) of those parts: the scale of the texture the filter saw
        (None if none was removed).
    issues : tuple of QualityIssue
        why the segmentation looks implausible, if it does.
    """

    crack_area_fraction: float
    line_fraction: float
    dangling_end_density: float
    ends_per_junction: float
    boundary_share: float
    mean_segment_length: float
    near_minimum_share: float
    fragments_removed: int
    texture_scale: float | None
    issues: tuple[QualityIssue, ...]

    @property
    def trustworthy(self) -> bool:
        """Whether no measure is out of the range of a crack network."""
        return not self.issues

    @property
    def warnings(self) -> tuple[str, ...]:
        """The issues as sentences: what is wrong, and what to change."""
        return tuple(str(issue) for issue in self.issues)


def network_quality(
    *,
    crack_area_fraction: float,
    line_fraction: float,
    ends: int,
    junctions: int,
    face_area: float,
    boundary_share: float,
    skeleton_length: float,
    radii: np.ndarray,
    min_radius: float,
    fragment_extents: np.ndarray | None = None,
) -> NetworkQuality:
    """Return the quality of a crack network from its measures (see :class:`NetworkQuality`).

    Parameters
    ----------
    crack_area_fraction, line_fraction : float
        crack pixels and line-mask pixels over the face's pixels.
    ends, junctions : int
        skeleton pixels with one neighbour, and with three or more.
    face_area : float
        area of the face analysed (m²).
    boundary_share : float
        share of the skeleton between two regions.
    skeleton_length : float
        length of the skeleton (m).
    radii : ndarray
        equivalent radii of the regions kept (m).
    min_radius : float
        equivalent radius of the smallest region counted (m).
    fragment_extents : ndarray, optional
        extents (m) of the line-mask parts removed as too short.

    Issues are raised only when the network encloses regions: an image without a
    crack network is no segmentation failure.
    """
    radii = np.asarray(radii, dtype=float)
    no_junction = float("inf") if ends else 0.0
    ratio = ends / junctions if junctions else no_junction
    # a trivalent network: each junction ends three segments, each end one
    segments = max(1.0, (ends + 3 * junctions) / 2)
    mean_segment = skeleton_length / segments if skeleton_length > 0 else 0.0
    near = float(np.mean(radii <= NEAR_MINIMUM * min_radius)) if radii.size else 0.0
    extents = np.asarray([] if fragment_extents is None else fragment_extents, dtype=float)
    texture = float(np.median(extents)) if extents.size else None
    issues = []
    if radii.size:
        if crack_area_fraction > MAX_CRACK_AREA_FRACTION:
            issues.append(
                QualityIssue(
                    "crack_area",
                    f"crack area fraction {crack_area_fraction:.0%} above "
                    f"{MAX_CRACK_AREA_FRACTION:.0%}",
                    "texture or shading taken for cracks? raise --high-contrast, or train "
                    "a segmenter on this surface (train-segmenter)",
                )
            )
        if line_fraction > MAX_LINE_FRACTION:
            issues.append(
                QualityIssue(
                    "flooded",
                    f"the line mask covers {line_fraction:.0%} of the face (above "
                    f"{MAX_LINE_FRACTION:.0%}): its skeleton is a grid of false lines",
                    "raise --high-contrast or --low-contrast, check --invert, or train "
                    "a segmenter on this surface",
                )
            )
        if ratio > 1:
            issues.append(
                QualityIssue(
                    "fragments",
                    f"{ends} dangling crack ends for {junctions} junctions: the lines found "
                    "are fragments, not a network of cells",
                    "check --pixel-size and --crack-width, or raise --bridge-length if "
                    "the cracks are interrupted",
                )
            )
        if boundary_share < MIN_BOUNDARY_SHARE:
            issues.append(
                QualityIssue(
                    "open_lines",
                    f"only {boundary_share:.0%} of the crack lines bound a region",
                    "most close no cell: the statistics describe a few cells of an open pattern",
                )
            )
        if near > MAX_NEAR_MINIMUM:
            issues.append(
                QualityIssue(
                    "radii_at_minimum",
                    f"{near:.0%} of the regions are within {NEAR_MINIMUM:g} times the "
                    f"smallest region's radius ({min_radius * 1e3:.3g} mm): the radii pile "
                    "against the cut",
                    "the regions are the texture's grain, not cells: raise "
                    "--min-crack-length or --high-contrast, or train a segmenter",
                )
            )
        mean_radius = float(radii.mean())
        if mean_segment < MIN_SEGMENT_OVER_RADIUS * mean_radius:
            issues.append(
                QualityIssue(
                    "short_segments",
                    f"the crack lines between junctions average {mean_segment * 1e3:.3g} mm, "
                    f"under {MIN_SEGMENT_OVER_RADIUS:g} of the mean cell radius "
                    f"({mean_radius * 1e3:.3g} mm)",
                    "short fragments cut the cells: raise --spur-length or --min-crack-length",
                )
            )
        median_diameter = 2 * float(np.median(radii))
        if (
            texture is not None
            and extents.size > radii.size
            and median_diameter < TEXTURE_CELL_FACTOR * texture
        ):
            issues.append(
                QualityIssue(
                    "texture_sized_cells",
                    f"the cells' median diameter ({median_diameter * 1e3:.3g} mm) is under "
                    f"{TEXTURE_CELL_FACTOR:g} times the texture fragments' extent "
                    f"({texture * 1e3:.3g} mm; {extents.size} removed)",
                    "the cells are the texture's size: they may be closed by texture; "
                    "check regions.png, or train a segmenter on this surface",
                )
            )
    return NetworkQuality(
        crack_area_fraction=crack_area_fraction,
        line_fraction=line_fraction,
        dangling_end_density=ends / face_area if face_area > 0 else 0.0,
        ends_per_junction=ratio,
        boundary_share=boundary_share,
        mean_segment_length=mean_segment,
        near_minimum_share=near,
        fragments_removed=int(extents.size),
        texture_scale=texture,
        issues=tuple(issues),
    )
