"""The ``beamparticle analyze-image`` command: a thin layer over the imaging pipeline."""

from __future__ import annotations

import logging
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from beamparticle.errors import InputError
from beamparticle.imaging.io import MAX_PIXELS
from beamparticle.imaging.units import SIZES
from beamparticle.terminal import fail


class ThresholdMethod(StrEnum):
    ridges = "ridges"
    otsu = "otsu"
    sauvola = "sauvola"


class IntervalMethod(StrEnum):
    observed = "observed"
    bootstrap = "bootstrap"


#: the results printed after a run, with the network's quality
_PRINTED = (
    "n_regions",
    "mean_equivalent_radius_m",
    "weibull_shape",
    "weibull_scale_m",
    "ks_statistic",
    "ks_pvalue",
    "crack_area_fraction",
    "crack_length_density_m_per_m2",
    "region_density_per_m2",
    "dangling_end_density_per_m2",
    "boundary_share",
    "gaps_bridged",
    "trustworthy",
)


def _default_out(image: Path) -> Path:
    return Path("runs") / f"{image.stem}-analysis-{time.strftime('%Y%m%d-%H%M%S')}"


def _option_name(key: str | None) -> str | None:
    """The command-line spelling of an option key (``closing_radius`` -> ``--closing-radius``)."""
    options = {
        "pixel_size", "crop", "confidence", "ks_samples", "sauvola_window", "sauvola_k",
        "min_contrast", "bootstrap_samples", "seed", "bridge_angle", "crack_width",
        "background_scale", "low_contrast", "high_contrast", "texture_window", "face",
        "segmenter",
        *dict(SIZES),
    }  # fmt: skip
    return f"--{key.replace('_', '-')}" if key in options else key


def _size_help(name: str, what: str) -> str:
    from beamparticle.imaging.pipeline import AnalysisOptions
    from beamparticle.imaging.units import describe_size

    power = dict(SIZES)[name]
    default = AnalysisOptions.__dataclass_fields__[name].default
    given = "the threshold's own" if default is None else describe_size(default, power=power)
    return f"{what}: {'m2' if power == 2 else 'm'}, or px (default {given})"


def _threshold(method: ThresholdMethod, given: dict):
    """Return the binarisation strategy of `method` with the options `given` (None: default)."""
    from beamparticle.imaging.binarize import Otsu, Ridges, Sauvola
    from beamparticle.imaging.units import parse_size

    if method is ThresholdMethod.sauvola:
        window = parse_size(given["sauvola_window"], key="sauvola_window")
        return Sauvola(window=window, k=given["sauvola_k"])
    if method is ThresholdMethod.otsu:
        return Otsu(min_contrast=given["min_contrast"])
    ridges = {key: given[key] for key in ("low_contrast", "high_contrast") if given[key]}
    for key in ("background_scale", "texture_window"):
        if given[key] is not None:
            ridges[key] = parse_size(given[key], key=key)
    return Ridges(above_texture=given["above_texture"], **ridges)


def _face(text: str):
    """Return the face strategy named by `text`: auto, whole, or a mask image's path."""
    from beamparticle.imaging.face import AutoFace, FaceMask, WholeImage
    from beamparticle.imaging.io import read_image

    if text == "auto":
        return AutoFace()
    if text == "whole":
        return WholeImage()
    return FaceMask(read_image(text) > 0.5, source=str(Path(text).absolute()))


def _face_file(text: str) -> Path | None:
    return None if text in ("auto", "whole") else Path(text)


def _ridges_help(what: str, name: str) -> str:
    from beamparticle.imaging.binarize import Ridges

    default = Ridges.__dataclass_fields__[name].default
    text = " ".join(f"{v:g}" for v in default) if isinstance(default, tuple) else f"{default:g}"
    return f"ridges: {what} (default {text})"


def _crack_width_help() -> str:
    from beamparticle.imaging.segmentation import DEFAULT_CRACK_WIDTH

    narrow, wide = DEFAULT_CRACK_WIDTH
    return f"narrowest and widest crack width, m or px (default {narrow:g} {wide:g})"


def analyze_image(
    image: Annotated[Path, typer.Argument(help="image of a cracked surface (PNG, JPEG, TIFF)")],
    pixel_size: Annotated[
        float | None,
        typer.Option(
            "--pixel-size",
            help="side of a pixel (m), 1e-6 to 1e-2; 50e-6 = 50 µm (assumed if not given)",
        ),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="run directory (default runs/<image>-analysis-<time>)"),
    ] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace --out")] = False,
    threshold: Annotated[
        ThresholdMethod | None,
        typer.Option(
            "--threshold",
            help="ridges (thin dark lines; photographs; the default), otsu (clean, even "
            "light) or sauvola",
        ),
    ] = None,
    segmenter: Annotated[
        Path | None,
        typer.Option(
            "--segmenter",
            help="a segmenter file (train-segmenter) that finds the crack pixels instead "
            "of --threshold",
        ),
    ] = None,
    crack_width: Annotated[
        tuple[str, str] | None,
        typer.Option("--crack-width", help=_crack_width_help()),
    ] = None,
    face: Annotated[
        str,
        typer.Option(
            "--face",
            help="the specimen's face: auto (told from a much darker or lighter "
            "background), whole (the whole image), or a mask image (white on the face)",
        ),
    ] = "auto",
    background_scale: Annotated[
        str | None,
        typer.Option(
            "--background-scale",
            help=_ridges_help("scale of the background smoothing, m or px", "background_scale"),
        ),
    ] = None,
    low_contrast: Annotated[
        float | None,
        typer.Option(
            "--low-contrast",
            help=_ridges_help("relative depth of the faintest line kept", "low_contrast"),
        ),
    ] = None,
    high_contrast: Annotated[
        float | None,
        typer.Option(
            "--high-contrast",
            help=_ridges_help("relative depth of a line starting a crack", "high_contrast"),
        ),
    ] = None,
    above_texture: Annotated[
        bool,
        typer.Option(
            "--above-texture/--not-above-texture",
            help="ridges: raise the thresholds above the surface's texture",
        ),
    ] = True,
    texture_window: Annotated[
        str | None,
        typer.Option(
            "--texture-window",
            help=_ridges_help(
                "side of the blocks measuring the texture, m or px", "texture_window"
            ),
        ),
    ] = None,
    sauvola_window: Annotated[
        str, typer.Option("--sauvola-window", help="Sauvola window side: m, or px (51px)")
    ] = "51px",
    sauvola_k: Annotated[float, typer.Option("--sauvola-k", help="Sauvola sensitivity k")] = 0.2,
    min_contrast: Annotated[
        float,
        typer.Option("--min-contrast", help="Otsu: least crack/surface grey contrast"),
    ] = 0.1,
    invert: Annotated[
        bool, typer.Option("--invert", help="cracks are light on a dark surface")
    ] = False,
    crop: Annotated[
        tuple[int, int, int, int] | None,
        typer.Option("--crop", help="LEFT TOP RIGHT BOTTOM pixels of the part analysed"),
    ] = None,
    speck_area: Annotated[
        str | None,
        typer.Option("--speck-area", help=_size_help("speck_area", "largest crack speck removed")),
    ] = None,
    hole_area: Annotated[
        str | None,
        typer.Option("--hole-area", help=_size_help("hole_area", "largest hole in cracks filled")),
    ] = None,
    void_diameter: Annotated[
        str | None,
        typer.Option(
            "--void-diameter", help=_size_help("void_diameter", "largest air void (0: keep)")
        ),
    ] = None,
    closing_radius: Annotated[
        str | None,
        typer.Option(
            "--closing-radius", help=_size_help("closing_radius", "gap-closing disk radius")
        ),
    ] = None,
    min_crack_length: Annotated[
        str | None,
        typer.Option(
            "--min-crack-length",
            help=_size_help("min_crack_length", "shortest crack kept before bridging (0: all)"),
        ),
    ] = None,
    spur_length: Annotated[
        str | None,
        typer.Option(
            "--spur-length", help=_size_help("spur_length", "longest skeleton spur removed")
        ),
    ] = None,
    bridge_length: Annotated[
        str | None,
        typer.Option(
            "--bridge-length",
            help=_size_help("bridge_length", "longest gap bridged along a crack (0: none)"),
        ),
    ] = None,
    bridge_angle: Annotated[
        float,
        typer.Option("--bridge-angle", help="half-angle of the bridging cone (degrees)"),
    ] = 30.0,
    min_region_area: Annotated[
        str | None,
        typer.Option(
            "--min-region-area", help=_size_help("min_region_area", "smallest region kept")
        ),
    ] = None,
    confidence: Annotated[
        float, typer.Option("--confidence", help="level of the Weibull intervals")
    ] = 0.95,
    intervals: Annotated[
        IntervalMethod,
        typer.Option("--intervals", help="observed (Fisher information) or bootstrap"),
    ] = IntervalMethod.observed,
    bootstrap_samples: Annotated[
        int, typer.Option("--bootstrap-samples", help="bootstrap resamples")
    ] = 999,
    ks_samples: Annotated[
        int, typer.Option("--ks-samples", help="Monte Carlo samples of the KS p-value (0: none)")
    ] = 199,
    seed: Annotated[int, typer.Option("--seed", help="seed of the Monte Carlo draws")] = 0,
    figures: Annotated[
        bool, typer.Option("--figures/--no-figures", help="write PNG figures")
    ] = True,
    max_pixels: Annotated[
        int,
        typer.Option("--max-pixels", help="largest image read, checked before decoding (px)"),
    ] = MAX_PIXELS,
    page: Annotated[
        int | None,
        typer.Option("--page", help="page of a multi-page TIFF or animated PNG (from 0)"),
    ] = None,
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="log the stages")] = False,
) -> None:
    """Measure the regions enclosed by cracks in IMAGE and fit a Weibull law to their radii."""
    from beamparticle import api
    from beamparticle.imaging.pipeline import DEFAULT_PIXEL_SIZE, AnalysisOptions
    from beamparticle.imaging.statistics import Bootstrap, ObservedInformation
    from beamparticle.imaging.units import parse_size

    logging.basicConfig(
        level=logging.INFO if verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    sizes = {
        "speck_area": speck_area,
        "hole_area": hole_area,
        "void_diameter": void_diameter,
        "closing_radius": closing_radius,
        "min_crack_length": min_crack_length,
        "spur_length": spur_length,
        "bridge_length": bridge_length,
        "min_region_area": min_region_area,
    }
    try:
        if seed < 0:
            raise InputError(f"expected a non-negative integer, got {seed}", key="seed")
        if segmenter is not None and threshold is not None:
            raise InputError(
                "expected either --segmenter or --threshold, got both", key="segmenter"
            )
        method = _threshold(
            threshold or ThresholdMethod.ridges,
            {
                "background_scale": background_scale,
                "above_texture": above_texture,
                "texture_window": texture_window,
                "low_contrast": low_contrast,
                "high_contrast": high_contrast,
                "sauvola_window": sauvola_window,
                "sauvola_k": sauvola_k,
                "min_contrast": min_contrast,
            },
        )
        if segmenter is not None:
            from beamparticle.imaging.segmenter import Segmenter, Trained

            method = Trained(Segmenter.load(segmenter), source=str(segmenter.absolute()))
        widths = {}
        if crack_width is not None:
            widths["crack_width"] = tuple(parse_size(w, key="crack_width") for w in crack_width)
        options = AnalysisOptions(
            pixel_size=DEFAULT_PIXEL_SIZE if pixel_size is None else pixel_size,
            **widths,
            threshold=method,
            face=_face(face),
            invert=invert,
            crop=crop,
            **{name: parse_size(text, key=name) for name, text in sizes.items() if text},
            bridge_angle=bridge_angle,
            confidence=confidence,
            intervals=(
                Bootstrap(n_resamples=bootstrap_samples)
                if intervals is IntervalMethod.bootstrap
                else ObservedInformation()
            ),
            ks_samples=ks_samples,
        )
        analysis = api.analyze_image(
            image,
            out or _default_out(image),
            options=options,
            overwrite=overwrite,
            seed=seed,
            figures=figures,
            max_pixels=max_pixels,
            page=page,
            inputs=tuple(path for path in (segmenter, _face_file(face)) if path is not None),
            metadata={"pixel_size_given": pixel_size is not None},
        )
    except InputError as error:
        key = _option_name(error.key)
        fail(f"{key}: {error.detail}" if key else str(error))
    results = analysis.results
    typer.echo(f"analyze-image: results in {analysis.path}")
    if pixel_size is None:
        typer.echo(
            f"note: --pixel-size not given: assuming {DEFAULT_PIXEL_SIZE:g} m per pixel (the "
            "reference study's camera); every size in m depends on it",
            err=True,
        )
    if results["message"]:
        typer.echo(f"  note: {results['message']}")
    for warning in results["warnings"]:
        typer.echo(f"warning: {warning}", err=True)
    for name in _PRINTED:
        value = results[name]
        if value is not None:
            text = f"{value:.6g}" if type(value) is float else str(value)
            typer.echo(f"  {name} = {text}")
