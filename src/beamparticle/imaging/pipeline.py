"""The whole analysis: grey image -> cracks -> closed regions -> statistics.

:func:`analyze_cracks` runs every stage on an array (a photograph read by
:func:`~beamparticle.imaging.io.read_image`, or a rendered lattice crack pattern) and
returns a :class:`CrackAnalysis`, whose :meth:`~CrackAnalysis.save` writes the
tables, figures and ``summary.json`` of the ``analyze-image`` command.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging import clean, gaps
from beamparticle.imaging.binarize import Ridges, Threshold
from beamparticle.imaging.face import AutoFace, FaceFinder, face_margin
from beamparticle.imaging.io import as_grey, crop_image, crop_shape
from beamparticle.imaging.pattern import region_density, skeleton_length
from beamparticle.imaging.quality import NetworkQuality, network_quality
from beamparticle.imaging.regions import Regions, measure_regions
from beamparticle.imaging.ridges import crack_scales
from beamparticle.imaging.segmentation import DEFAULT_CRACK_WIDTH
from beamparticle.imaging.statistics import (
    MIN_SAMPLE,
    Bootstrap,
    EmpiricalDistribution,
    ObservedInformation,
    WeibullFit,
    empirical_distribution,
    fit_weibull,
)
from beamparticle.imaging.units import SIZES, Size, describe_size, in_pixels
from beamparticle.progress import NullProgress

__all__ = [
    "DEFAULT_PIXEL_SIZE",
    "PIXEL_SIZE_RANGE",
    "SIZES",
    "AnalysisOptions",
    "CrackAnalysis",
    "analyze_cracks",
]

logger = logging.getLogger(__name__)

#: the reference study's photographs: one pixel is 50 µm
DEFAULT_PIXEL_SIZE = 50e-6
#: plausible pixel sizes of photographs of specimens (m): from 1 µm (a microscope) to
#: 10 mm (a wall photographed whole); outside, the value is a typing error
PIXEL_SIZE_RANGE = (1e-6, 1e-2)

#: level of the Kolmogorov-Smirnov test below which a warning says the Weibull law is
#: rejected
KS_LEVEL = 0.05

#: stages of the analysis, in order (the keys of ``CrackAnalysis.timings``)
STAGES = (
    "binarize",
    "clean",
    "close",
    "skeleton",
    "bridge",
    "regions",
    "measures",
    "statistics",
)


@dataclass(frozen=True, kw_only=True)
class AnalysisOptions:
    """Options of the crack image analysis; sizes in SI units or :class:`Pixels`.

    The defaults are SI sizes, for photographs of concrete faces at any pixel size:
    the same surface photographed at 50 µm and at 100 µm per pixel gives the same
    statistics. Sizes given in :class:`Pixels` make the analysis of one image the
    same in pixels whatever its scale (results then scale exactly with
    ``pixel_size``).

    Attributes
    ----------
    pixel_size : float
        side of a pixel (m), within :data:`PIXEL_SIZE_RANGE`; 50 µm in the
        reference study.
    crack_width : tuple of (float or Pixels)
        ``(narrowest, widest)`` crack width (m or px): the ridge filter's scales span
        them; a hole of the line mask no wider than the widest is filled, a part
        thicker than twice it is a void, a region no wider than it is no cell.
    threshold : Threshold
        binarisation strategy (:mod:`~beamparticle.imaging.binarize`); default
        :class:`~beamparticle.imaging.ridges.Ridges`.
    face : FaceFinder
        how the specimen's face is told from what lies beyond it
        (:mod:`~beamparticle.imaging.face`); default :class:`AutoFace`.
    invert : bool
        cracks are light on a dark surface.
    crop : tuple of int or None
        ``(left, top, right, bottom)`` pixels of the image analysed, or None.
    speck_area : float or Pixels
        crack components of at most this area are noise and removed (m² or px²).
    hole_area : float or Pixels
        surface holes of at most this area inside cracks are filled (m² or px²):
        pores' rims, cells smaller than the smallest region.
    void_diameter : float or Pixels
        diameter of the largest air void (m or px): compact spots of at most its
        disk's area are voids, not cracks (:func:`~beamparticle.imaging.clean.remove_voids`);
        0 keeps them.
    closing_radius : float, Pixels or None
        radius of the disk closing the gaps of cracks (m or px); gaps up to about
        twice the radius are bridged; 0 disables closing; None: the threshold's
        own (3 px for Otsu and Sauvola, none for Ridges).
    min_crack_length : float or Pixels
        connected parts of the line mask spanning less than this (bounding-box
        diagonal, m or px) are texture fragments, outlines or specks, removed before
        any gap is bridged; 0 keeps them.
    spur_length : float or Pixels
        skeleton branches from an end to a junction shorter than this are spurs
        and removed (m or px).
    bridge_length : float or Pixels
        longest gap bridged from a dangling skeleton end along its crack (m or px),
        in the direction of the last half of that length of the crack; 0 disables
        bridging.
    bridge_angle : float
        half-angle of the cone around the crack's direction in which a bridge may
        go (degrees).
    min_region_area : float or Pixels
        smallest region kept for the statistics (m² or px²).
    confidence : float
        level of the Weibull confidence intervals.
    intervals : ObservedInformation or Bootstrap
        interval strategy, :class:`ObservedInformation` (default) or :class:`Bootstrap`.
    ks_samples : int
        Monte Carlo samples of the Kolmogorov-Smirnov p-value (0: no p-value).
    """

    pixel_size: float = DEFAULT_PIXEL_SIZE
    crack_width: tuple[Size, Size] = DEFAULT_CRACK_WIDTH
    threshold: Threshold = field(default_factory=Ridges)
    face: FaceFinder = field(default_factory=AutoFace)
    invert: bool = False
    crop: tuple[int, int, int, int] | None = None
    speck_area: Size = 5e-8
    hole_area: Size = 2.5e-7
    void_diameter: Size = 1e-3
    closing_radius: Size | None = None
    min_crack_length: Size = 3e-3
    spur_length: Size = 3e-4
    bridge_length: Size = 1e-3
    bridge_angle: float = 30.0
    min_region_area: Size = 2.5e-7
    confidence: float = 0.95
    intervals: ObservedInformation | Bootstrap = field(default_factory=ObservedInformation)
    ks_samples: int = 199

    def __post_init__(self) -> None:
        dx = self.pixel_size
        low, high = PIXEL_SIZE_RANGE
        if not (isinstance(dx, (int, float)) and math.isfinite(dx) and dx > 0):
            raise InputError(f"expected a positive pixel size (m), got {dx}", key="pixel_size")
        if not low <= dx <= high:
            raise InputError(
                f"expected a pixel size from {low:g} to {high:g} m (photographs of "
                f"specimens), got {dx:g}",
                key="pixel_size",
            )
        if not 0 < self.confidence < 1:
            raise InputError(
                f"expected 0 < confidence < 1, got {self.confidence}", key="confidence"
            )
        if int(self.ks_samples) != self.ks_samples or self.ks_samples < 0:
            raise InputError(
                f"expected a non-negative integer, got {self.ks_samples}", key="ks_samples"
            )
        if not 0 < self.bridge_angle < 90:
            raise InputError(
                f"expected an angle between 0 and 90 degrees, got {self.bridge_angle}",
                key="bridge_angle",
            )
        # convert once so that a bad size fails before any work
        for name, power in SIZES:
            self.pixels(name, power=power)
        crack_scales(self.crack_width, dx)
        self.threshold.describe(pixel_size=dx, crack_width=self.crack_width)

    def size(self, name: str) -> Size:
        """Return the option `name` as given, the closing radius resolved."""
        if name == "closing_radius" and self.closing_radius is None:
            return self.threshold.closing_radius
        return getattr(self, name)

    def pixels(self, name: str, *, power: int = 1) -> float:
        """Return the option `name` in pixels (px, or px² if `power` is 2)."""
        return in_pixels(self.size(name), self.pixel_size, key=name, power=power)

    @property
    def widest_crack_px(self) -> float:
        """The widest crack (px)."""
        return in_pixels(self.crack_width[1], self.pixel_size, key="crack_width")

    @property
    def closing_radius_px(self) -> int:
        return round(self.pixels("closing_radius"))

    @property
    def void_area_px(self) -> float:
        """Area of the largest void's disk (px²)."""
        return math.pi / 4 * self.pixels("void_diameter") ** 2

    def check_image(self, shape: tuple[int, int]) -> tuple[int, int]:
        """Return the shape analysed (after the crop) of an image of `shape`.

        Raises :class:`InputError` naming the option if the crop is outside the
        image, or if the closing disk or the threshold's window does not fit in it:
        checked before any work or any file is written.
        """
        self.face.check(shape, crop=self.crop)
        rows, cols = crop_shape(shape, self.crop)
        radius = self.closing_radius_px
        if 2 * radius + 1 > min(rows, cols):
            raise InputError(
                f"expected a closing disk smaller than the image ({min(rows, cols)} px), "
                f"got {describe_size(self.size('closing_radius'))} = radius {radius} px",
                key="closing_radius",
            )
        self.threshold.check(
            (rows, cols), pixel_size=self.pixel_size, crack_width=self.crack_width
        )
        return rows, cols

    def small_defaults(self) -> tuple[str, ...]:
        """Return a warning for each size left at its default that is under 2 px here.

        The defaults are SI sizes for photographs of concrete faces; at a coarse pixel
        (a wall photographed whole) a default of a fraction of a pixel does nothing:
        the warning says so and how to give it in pixels.
        """
        fields = type(self).__dataclass_fields__
        warnings = []
        for name, power in SIZES:
            value = getattr(self, name)
            if value is None or value != fields[name].default or value == 0:
                continue
            px = self.pixels(name, power=power)
            smallest = 2.0**power  # 2 px, or an area of 2 x 2 px
            if px < smallest:
                unit = "px" if power == 1 else "px2"
                option = "--" + name.replace("_", "-")
                warnings.append(
                    f"{option} {describe_size(value, power=power)} (the default) is "
                    f"{px:.2g} {unit} at {self.pixel_size:g} m per pixel: it does little or "
                    f"nothing; give it in pixels (e.g. {option} {smallest:g}{unit})"
                )
        return tuple(warnings)

    def describe(self) -> dict:
        """Return the options as recorded in ``summary.json`` (sizes in px and SI units)."""
        dx = self.pixel_size
        sizes = {}
        for name, power in SIZES:
            px = self.pixels(name, power=power)
            unit = "px" if power == 1 else "px2"
            si = "m" if power == 1 else "m2"
            sizes[f"{name}_{unit}"] = round(px) if name == "closing_radius" else px
            sizes[f"{name}_{si}"] = px * dx**power
            sizes[f"{name}_given"] = describe_size(self.size(name), power=power)
        return {
            "pixel_size_m": dx,
            "crack_width_m": [in_pixels(w, dx, key="crack_width") * dx for w in self.crack_width],
            "crack_width_given": [describe_size(w) for w in self.crack_width],
            "threshold": self.threshold.describe(pixel_size=dx, crack_width=self.crack_width),
            "face": self.face.describe(),
            "invert": self.invert,
            "crop": list(self.crop) if self.crop is not None else None,
            **sizes,
            "bridge_angle_deg": self.bridge_angle,
            "confidence": self.confidence,
            "intervals": self.intervals.describe(),
            "ks_samples": self.ks_samples,
        }


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


@dataclass(frozen=True)
class CrackAnalysis:
    """Everything the analysis of one image produced.

    Attributes
    ----------
    grey : ndarray
        the (cropped) grey image analysed, values in [0, 1].
    cracks : ndarray
        crack pixels after binarisation and cleaning (before gap closing).
    closed : ndarray
        the line mask (as wide as the ridge filter for :class:`Ridges`, the crack
        pixels for the grey thresholds) after cleaning and gap closing.
    skeleton : ndarray
        one-pixel crack lines of ``closed``, spurs pruned, gaps bridged.
    regions : Regions
        the closed regions kept, measured in SI units.
    weibull : WeibullFit or None
        Weibull fit of the equivalent radii, or None with fewer than 3 regions or
        all of one size.
    distribution : EmpiricalDistribution or None
        empirical distribution of the equivalent radii, or None without regions.
    outside : ndarray
        the pixels that are not the specimen's face (none if the whole image is).
    crack_area_fraction, crack_length_density, region_density : float
        crack pixels / face pixels; skeleton length per unit face area (m/m²);
        regions per unit area (1/m², border-corrected).
    quality : NetworkQuality
        measures of the network's plausibility, its issues and whether it is
        trustworthy.
    n_bridges : int
        gaps bridged along the cracks.
    options : AnalysisOptions
        the options used.
    message : str or None
        why there are no statistics (no region, too few), or None.
    warnings : tuple of str
        why the results may not be trusted: defaults under 2 px at this pixel size
        (:meth:`AnalysisOptions.small_defaults`), the network quality's issues, and a
        Weibull law rejected by the Kolmogorov-Smirnov test at :data:`KS_LEVEL`.
    timings : dict of str to float
        wall time of each stage (s).
    """

    grey: np.ndarray
    cracks: np.ndarray
    closed: np.ndarray
    skeleton: np.ndarray
    outside: np.ndarray
    regions: Regions
    weibull: WeibullFit | None
    distribution: EmpiricalDistribution | None
    crack_area_fraction: float
    crack_length_density: float
    region_density: float
    quality: NetworkQuality
    n_bridges: int
    options: AnalysisOptions
    message: str | None
    warnings: tuple[str, ...]
    timings: dict[str, float]

    @property
    def image_area(self) -> float:
        """Area of the analysed image (m²)."""
        return self.grey.size * self.options.pixel_size**2

    @property
    def face_area(self) -> float:
        """Area of the specimen's face in the analysed image (m²)."""
        return np.count_nonzero(~self.outside) * self.options.pixel_size**2

    def results(self) -> dict:
        """Return the key numbers (SI units), as under ``results`` in ``summary.json``."""
        radii = self.regions.equivalent_radius
        fit = self.weibull
        rows, cols = self.grey.shape
        return {
            "n_regions": self.regions.count,
            "n_regions_cut_by_border": self.regions.n_border,
            "n_regions_below_min_area": self.regions.n_small,
            "mean_equivalent_radius_m": float(radii.mean()) if radii.size else None,
            "weibull_shape": fit.shape if fit else None,
            "weibull_shape_interval": list(fit.shape_interval) if fit else None,
            "weibull_scale_m": fit.scale if fit else None,
            "weibull_scale_interval_m": list(fit.scale_interval) if fit else None,
            "weibull_confidence": fit.confidence if fit else self.options.confidence,
            "ks_statistic": fit.ks_statistic if fit else None,
            "ks_pvalue": fit.ks_pvalue if fit else None,
            "crack_area_fraction": self.crack_area_fraction,
            "crack_length_density_m_per_m2": self.crack_length_density,
            "region_density_per_m2": self.region_density,
            "dangling_end_density_per_m2": self.quality.dangling_end_density,
            "dangling_ends_per_junction": _finite_or_none(self.quality.ends_per_junction),
            "boundary_share": self.quality.boundary_share,
            "line_fraction": self.quality.line_fraction,
            "mean_segment_length_m": self.quality.mean_segment_length,
            "near_minimum_share": self.quality.near_minimum_share,
            "fragments_removed": self.quality.fragments_removed,
            "texture_scale_m": self.quality.texture_scale,
            "face_fraction": self.face_area / self.image_area,
            "trustworthy": self.quality.trustworthy,
            "quality_issues": [issue.code for issue in self.quality.issues],
            "gaps_bridged": self.n_bridges,
            "image_pixels": [cols, rows],
            "image_size_m": [cols * self.options.pixel_size, rows * self.options.pixel_size],
            "message": self.message,
            "warnings": list(self.warnings),
        }

    def save(self, directory: str | Path, *, figures: bool = True, metadata: dict | None = None):
        """Write ``regions.csv``, ``distribution.csv``, ``summary.json`` and the figures.

        `metadata` (image file, versions, wall time...) is added to ``summary.json``
        beside ``results`` and ``options``. Returns the list of paths written.
        """
        from beamparticle.info import versions
        from beamparticle.io import write_csv, write_json

        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        written = [write_csv(directory / "regions.csv", self.regions.columns())]
        written.append(write_csv(directory / "distribution.csv", self._distribution_columns()))
        if figures:
            from beamparticle.imaging.figures import save_figures

            written += save_figures(self, directory)
        summary = {
            **(metadata or {}),
            "results": self.results(),
            "options": self.options.describe(),
            "timings_s": self.timings,
            "versions": versions(),
        }
        written.append(write_json(directory / "summary.json", summary))
        return written

    def _distribution_columns(self) -> dict[str, np.ndarray]:
        empirical = self.distribution
        if empirical is None:
            empty = np.empty(0)
            return {
                "equivalent_radius_m": empty,
                "empirical_cdf": empty,
                "empirical_cdf_low": empty,
                "empirical_cdf_high": empty,
                "weibull_cdf": empty,
            }
        fitted = (
            self.weibull.cdf(empirical.values)
            if self.weibull
            else np.full(empirical.values.shape, np.nan)
        )
        return {
            "equivalent_radius_m": empirical.values,
            "empirical_cdf": empirical.probability,
            "empirical_cdf_low": empirical.low,
            "empirical_cdf_high": empirical.high,
            "weibull_cdf": fitted,
        }


def analyze_cracks(
    image: np.ndarray,
    options: AnalysisOptions | None = None,
    *,
    rng: np.random.Generator | None = None,
    progress=None,
) -> CrackAnalysis:
    """Return the analysis of the crack image `image` (grey or colour array).

    Stages: binarise (ridge filter and hysteresis by default; Otsu or Sauvola),
    remove specks, lone voids and fill small holes, close the gaps (disk closing,
    off by default), skeletonise, prune the skeleton's spurs and its stubs in voids,
    bridge the gaps along the cracks, label the regions between the crack lines
    (dropping those cut by the border or too small), measure the pattern and its
    quality, fit a Weibull law to the equivalent radii.

    Parameters
    ----------
    image : numpy.ndarray
        ``(rows, cols)`` grey or ``(rows, cols, 3|4)`` colour array (any numeric type;
        see :func:`~beamparticle.imaging.io.as_grey`). Not modified.
    options : AnalysisOptions, optional
        default options if None.
    rng : numpy.random.Generator, optional
        random generator of the Monte Carlo p-value and of bootstrap intervals
        (default: seeded with 0, so that results are reproducible).
    progress : Progress, optional
        progress reporter (:mod:`beamparticle.progress`); none by default.

    Examples
    --------
    >>> import numpy as np
    >>> from beamparticle.imaging import AnalysisOptions, analyze_cracks, render_cracks
    >>> grid = [[[x, 0.0], [x, 0.02]] for x in (0.005, 0.01, 0.015)]
    >>> grid += [[[0.0, y], [0.02, y]] for y in (0.005, 0.01, 0.015)]
    >>> image = render_cracks(grid, np.full(6, 2e-4), pixel_size=1e-4, extent=(0, 0, 0.02, 0.02))
    >>> result = analyze_cracks(image, AnalysisOptions(pixel_size=1e-4, ks_samples=0))
    >>> result.regions.count, round(float(result.regions.area.mean()) * 1e6, 1)  # mm²
    (4, 25.0)
    """
    options = options or AnalysisOptions()
    progress = progress or NullProgress()
    rng = rng if rng is not None else np.random.default_rng(0)
    dx = options.pixel_size
    grey = as_grey(image)
    options.check_image(grey.shape)
    grey = crop_image(grey, options.crop)
    surface = 1.0 - grey if options.invert else grey
    method = options.threshold
    timings: dict[str, float] = {}
    task = progress.start("analysing the image", len(STAGES))
    clock = time.perf_counter()

    def done(stage: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[stage] = now - clock
        clock = now
        logger.info("%s: %.3f s", stage, timings[stage])
        task.advance(stage=stage)

    outside = options.face.outside(
        surface, pixel_size=dx, crack_width=options.crack_width, crop=options.crop
    )
    if outside.all():
        raise InputError(
            "expected a face (the cracked surface) in the image, found none", key="face"
        )
    if outside.any():
        # no edge for the filters: what is beyond the face takes the face's grey level
        surface = np.where(outside, np.median(surface[~outside]), surface)
    segmentation = method.segment(surface, pixel_size=dx, crack_width=options.crack_width)
    widest = options.widest_crack_px
    # where a filter sees the face's edge: no crack line, and a region there is cut
    margin = face_margin(outside, reach=_filter_reach(options))
    lines = segmentation.lines & ~margin
    done("binarize")
    lines = clean.remove_specks(lines, max_area=options.pixels("speck_area", power=2))
    filled = clean.fill_enclosed(
        lines,
        dark=segmentation.dark,
        max_area=options.pixels("hole_area", power=2),
        max_width=widest,
    )
    cracks = filled & (segmentation.cracks | (filled & ~lines & segmentation.dark))
    fragments = clean.remove_short(
        filled,
        thick=clean.thick_parts(filled, width=2 * widest),
        min_length=options.pixels("min_crack_length"),
    )
    lines = fragments.lines
    cracks &= lines & ~fragments.thick
    lines = clean.remove_voids(lines, cracks, max_area=options.void_area_px)
    cracks &= lines
    done("clean")
    closed = clean.close_gaps(lines, radius=options.closing_radius_px)
    done("close")
    skeleton = gaps.thin_junctions(clean.skeleton(closed))
    voids = clean.void_cores(cracks, skeleton, within=closed, max_area=options.void_area_px)
    voids |= fragments.thick & closed
    skeleton = gaps.prune_spurs(
        skeleton, length=options.pixels("spur_length"), voids=voids, width=_mask_width(closed)
    )
    done("skeleton")
    skeleton, _, n_bridges = gaps.bridge_gaps(
        skeleton,
        reach=options.pixels("bridge_length"),
        angle=options.bridge_angle,
        min_branch=options.pixels("spur_length"),
        direction_length=options.pixels("bridge_length") / 2,
        edge=_edge(margin),
    )
    skeleton = gaps.thin_junctions(skeleton) & ~margin
    done("bridge")
    regions = measure_regions(
        skeleton,
        pixel_size=dx,
        min_area=options.pixels("min_region_area", power=2),
        min_width=widest,
        outside=margin if outside.any() else None,
        dark=segmentation.dark,
    )
    cracks = _on_lines(cracks, closed, skeleton)
    done("regions")
    branches = gaps.neighbour_count(skeleton)
    # the cracks that reach the border or the face's edge go on beyond it: their ends
    # are not dangling
    branches[[0, -1], :] = 0
    branches[:, [0, -1]] = 0
    if outside.any():
        from scipy import ndimage

        branches[ndimage.binary_dilation(margin, iterations=2)] = 0
    face_pixels = int(np.count_nonzero(~outside))
    face_area = face_pixels * dx**2
    length = skeleton_length(skeleton, pixel_size=dx)
    quality = network_quality(
        crack_area_fraction=np.count_nonzero(cracks) / face_pixels,
        line_fraction=np.count_nonzero(closed) / face_pixels,
        ends=int(np.count_nonzero(branches == 1)),
        junctions=int(np.count_nonzero(branches >= 3)),
        face_area=face_area,
        boundary_share=regions.boundary_share,
        skeleton_length=length,
        radii=regions.equivalent_radius,
        min_radius=math.sqrt(options.pixels("min_region_area", power=2) / math.pi) * dx,
        fragment_extents=fragments.removed_extent * dx,
    )
    length_density = length / face_area
    density = region_density(regions, image_shape=grey.shape, face_share=face_pixels / grey.size)
    done("measures")
    weibull, distribution, message = _statistics(regions, cracks, options, rng)
    done("statistics")
    task.close()
    warnings = [*options.small_defaults(), *quality.warnings]
    if weibull is not None and weibull.ks_pvalue < KS_LEVEL:
        warnings.append(
            f"the Kolmogorov-Smirnov test rejects the Weibull law at {KS_LEVEL:.0%} "
            f"(p = {weibull.ks_pvalue:.3g})"
        )
    return CrackAnalysis(
        grey=grey,
        cracks=cracks,
        closed=closed,
        skeleton=skeleton,
        outside=outside,
        regions=regions,
        weibull=weibull,
        distribution=distribution,
        crack_area_fraction=quality.crack_area_fraction,
        crack_length_density=length_density,
        region_density=density,
        quality=quality,
        n_bridges=n_bridges,
        options=options,
        message=message,
        warnings=tuple(warnings),
        timings=timings,
    )


def _filter_reach(options: AnalysisOptions) -> float:
    """How far (px) the segmentation's filters see: three times their largest scale."""
    scales = crack_scales(options.crack_width, options.pixel_size)
    return 3 * max(scales) + 2


def _mask_width(mask: np.ndarray) -> np.ndarray:
    """Return the width (px) of `mask` at each pixel: twice its distance to the surface.

    The chamfer distance (3-4 weights, within 8 % of the Euclidean) is enough to tell a
    bump's spur from a crack branching off, at a third of the cost.
    """
    from scipy import ndimage

    return (2 * ndimage.distance_transform_cdt(mask, metric="chessboard")).astype(np.float32)


def _edge(margin: np.ndarray) -> np.ndarray | None:
    """Return the pixels of `margin` next to the face (None without a margin)."""
    if not margin.any():
        return None
    from scipy import ndimage

    return margin & ~ndimage.binary_erosion(margin, border_value=1)


def _on_lines(cracks: np.ndarray, closed: np.ndarray, skeleton: np.ndarray) -> np.ndarray:
    """Return the crack pixels of the parts of `closed` that hold crack lines.

    A blob whose skeleton was pruned away (a pair of voids, a fragment) is no crack.
    """
    from skimage.measure import label

    parts = label(closed, connectivity=2)
    holding = np.zeros(int(parts.max()) + 1, dtype=bool)
    holding[parts[skeleton]] = True
    holding[0] = False
    return cracks & holding[parts]


def _statistics(regions: Regions, cracks: np.ndarray, options: AnalysisOptions, rng):
    """Return the Weibull fit, the empirical distribution and why either is missing."""
    radii = regions.equivalent_radius
    if not cracks.any():
        return None, None, "no crack found: the image has no crack line"
    if regions.count == 0:
        return (
            None,
            None,
            "no closed region found: no crack contour closes inside the image "
            f"({regions.n_border} regions cut by the border, {regions.n_small} below "
            "the minimum area)",
        )
    distribution = empirical_distribution(radii, confidence=options.confidence)
    if regions.count < MIN_SAMPLE:
        return (
            None,
            distribution,
            f"{regions.count} closed region(s): too few for a Weibull fit (at least {MIN_SAMPLE})",
        )
    if np.ptp(radii) == 0:
        return None, distribution, f"all {regions.count} regions have the same area: no fit"
    weibull = fit_weibull(
        radii,
        confidence=options.confidence,
        intervals=options.intervals,
        ks_samples=options.ks_samples,
        rng=rng,
    )
    return weibull, distribution, None
