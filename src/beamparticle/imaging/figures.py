"""Figures of a crack analysis: binary image, skeleton over the photograph, labelled
regions (the reference study's Figure 6), and the distribution of equivalent radii with
the fitted Weibull law (Figure 7)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from beamparticle.io.figures import new_figure, save_figure

__all__ = ["FIGURES", "save_figures"]

#: file names of the figures written by :func:`save_figures`
FIGURES = (
    "binary.png",
    "skeleton.png",
    "regions.png",
    "radius_histogram.png",
    "radius_cdf.png",
)

#: images larger than this (px per side) are reduced by blocks before drawing: a
#: 6.4 in figure at 150 dpi shows 960 px, and matplotlib would resample them anyway
_MAX_DRAWN = 1200


def _block(image: np.ndarray, func) -> np.ndarray:
    """Return `image` reduced by square blocks with `func` (max keeps thin cracks)."""
    from skimage.measure import block_reduce

    factor = math.ceil(max(image.shape[:2]) / _MAX_DRAWN)
    if factor <= 1:
        return image
    size = (factor, factor) + (1,) * (image.ndim - 2)
    return block_reduce(image, size, func=func)


def _extent_mm(analysis) -> tuple[float, float, float, float]:
    rows, cols = analysis.grey.shape
    dx_mm = analysis.options.pixel_size * 1e3
    return (0.0, cols * dx_mm, 0.0, rows * dx_mm)


def _image_figure(analysis, picture: np.ndarray, title: str, **imshow):
    rows, cols = analysis.grey.shape
    width = 6.4
    figure, axes = new_figure(width, max(2.0, width * rows / cols))
    axes.imshow(picture, extent=_extent_mm(analysis), interpolation="nearest", **imshow)
    axes.set_xlabel("x (mm)")
    axes.set_ylabel("y (mm)")
    axes.set_title(title)
    return figure


def binary_figure(analysis):
    """Cracks (after cleaning and gap closing) black on white."""
    cracks = _block(analysis.closed, np.max)
    return _image_figure(analysis, ~cracks, "Binary image (cracks in black)", cmap="gray")


#: the colour laid (half) over what is not the specimen's face
_OUTSIDE = np.array([0.2, 0.4, 0.9])


def skeleton_figure(analysis):
    """The crack skeleton in red over the grey photograph, what is not the face in blue."""
    grey = _block(analysis.grey, np.mean)
    lines = _block(analysis.skeleton, np.max)
    picture = np.repeat(grey[..., None], 3, axis=2)
    outside = _block(analysis.outside, np.max)
    picture[outside] = 0.5 * picture[outside] + 0.5 * _OUTSIDE
    picture[lines] = (0.9, 0.05, 0.05)
    title = "Crack skeleton over the image"
    if outside.any():
        title += " (blue: not the face)"
    return _image_figure(analysis, picture, title)


def regions_figure(analysis):
    """Each kept region in its own colour, dropped regions light grey, cracks black."""
    regions = analysis.regions
    colours = np.random.default_rng(0).uniform(0.35, 0.95, size=(regions.count + 1, 3))
    colours[0] = (0.92, 0.92, 0.92)
    factor = math.ceil(max(analysis.grey.shape) / _MAX_DRAWN)
    labels = regions.labels[::factor, ::factor]
    picture = colours[labels]
    outside = analysis.outside[::factor, ::factor]
    picture[outside] = _OUTSIDE
    picture[_block(analysis.skeleton, np.max)[: labels.shape[0], : labels.shape[1]]] = 0.0
    trust = "" if analysis.quality.trustworthy else " - NOT TRUSTWORTHY (see warnings)"
    figure = _image_figure(
        analysis,
        picture,
        f"Closed regions: {regions.count} kept, {regions.n_border} cut by the border{trust}",
    )
    if 0 < regions.count <= 150:
        axes = figure.axes[0]
        for label, x, y in zip(
            regions.label, regions.centroid_x * 1e3, regions.centroid_y * 1e3, strict=True
        ):
            axes.text(x, y, str(label), fontsize=5, ha="center", va="center")
    return figure


def _no_data(axes, message: str) -> None:
    axes.text(0.5, 0.5, message, ha="center", va="center", transform=axes.transAxes, wrap=True)


def histogram_figure(analysis):
    """Histogram (density) of equivalent radii with the fitted Weibull density."""
    figure, axes = new_figure()
    radii_mm = analysis.regions.equivalent_radius * 1e3
    fit = analysis.weibull
    if radii_mm.size:
        bins = max(5, min(40, int(round(2 * radii_mm.size ** (1 / 3)))))  # Rice rule
        axes.hist(
            radii_mm,
            bins=bins,
            density=True,
            color="0.7",
            edgecolor="0.3",
            label=f"{radii_mm.size} regions",
        )
    if fit:
        r = np.linspace(0, radii_mm.max() * 1.15, 400)
        axes.plot(
            r,
            fit.pdf(r * 1e-3) * 1e-3,
            "C3",
            lw=2,
            label=(
                f"Weibull: shape {fit.shape:.3g}, scale {fit.scale * 1e3:.3g} mm\n"
                f"KS D = {fit.ks_statistic:.3g}, p = {fit.ks_pvalue:.3g}"
            ),
        )
    if not radii_mm.size:
        _no_data(axes, analysis.message or "no region")
    else:
        axes.legend(fontsize=8)
    axes.set_xlabel("equivalent radius (mm)")
    axes.set_ylabel("probability density (1/mm)")
    axes.set_title("Distribution of equivalent radius")
    return figure


def cdf_figure(analysis):
    """Empirical distribution of equivalent radii, its band, and the fitted Weibull CDF."""
    figure, axes = new_figure()
    empirical = analysis.distribution
    fit = analysis.weibull
    if empirical is not None:
        r_mm = empirical.values * 1e3
        axes.step(r_mm, empirical.probability, where="post", color="k", label="empirical")
        axes.fill_between(
            r_mm,
            empirical.low,
            empirical.high,
            step="post",
            color="0.8",
            label=f"{empirical.confidence:.0%} pointwise band",
        )
        if fit:
            r = np.linspace(0, r_mm.max() * 1.15, 400)
            axes.plot(r, fit.cdf(r * 1e-3), "C3", lw=2, label="Weibull fit")
        axes.legend(fontsize=8, loc="lower right")
    else:
        _no_data(axes, analysis.message or "no region")
    axes.set_xlabel("equivalent radius (mm)")
    axes.set_ylabel("cumulative probability")
    axes.set_ylim(0, 1.02)
    return figure


def save_figures(analysis, directory: str | Path) -> list[Path]:
    """Write the figures of `analysis` (:data:`FIGURES`) into `directory`; return the paths."""
    directory = Path(directory)
    makers = (binary_figure, skeleton_figure, regions_figure, histogram_figure, cdf_figure)
    return [
        save_figure(make(analysis), directory / name)
        for make, name in zip(makers, FIGURES, strict=True)
    ]
