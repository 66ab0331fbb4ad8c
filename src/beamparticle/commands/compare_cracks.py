"""The ``beamparticle compare-cracks A B`` command: two crack-cell statistics side by side.

A and B are each a photograph (analysed with the default options of ``analyze-image``
at ``--pixel-size``), a ``regions.csv`` table, or a run directory holding one (the
output of ``analyze-image`` or of a ``surface_cracking`` study). The run directory
gets ``summary.json`` (both Weibull fits with their intervals, the two-sample KS test
``ks_statistic``, ``ks_pvalue``, and the verdict at ``--level``), the radii of both
(``radii_a.csv``, ``radii_b.csv``) and ``radius_comparison.png`` (histograms and
CDFs of both on one figure).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from beamparticle.errors import InputError
from beamparticle.imaging.io import MAX_PIXELS
from beamparticle.terminal import fail

__all__ = ["compare_cracks", "radii_of"]


#: the column of radii read from a ``regions.csv`` table
RADIUS_COLUMN = "equivalent_radius_m"


def _table_radii(table: Path):
    """The radii of the ``regions.csv`` table `table`, each checked (finite, positive)."""
    import csv
    import math

    import numpy as np

    if not table.is_file():
        raise InputError("cannot read the table: no such file", key=str(table))
    try:
        with table.open(newline="", encoding="utf-8") as stream:
            rows = list(csv.reader(stream))
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        raise InputError(f"cannot read the table ({error})", key=str(table)) from None
    if not rows or RADIUS_COLUMN not in rows[0]:
        raise InputError(f"expected a column {RADIUS_COLUMN}", key=str(table))
    column = rows[0].index(RADIUS_COLUMN)
    radii = []
    for number, row in enumerate(rows[1:], start=2):  # row 1: the header
        text = row[column] if column < len(row) else ""
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise InputError(
                f"row {number}: expected a positive, finite {RADIUS_COLUMN}, got {text!r}",
                key=str(table),
            )
        radii.append(value)
    return np.asarray(radii, dtype=float)


def radii_of(source: Path, *, pixel_size: float, seed: int, max_pixels: int | None = None):
    """Return the equivalent radii (m) of `source`: a run directory or ``regions.csv``
    (its ``equivalent_radius_m`` column), else an image analysed by the pipeline (of at
    most `max_pixels` pixels, default that of :func:`~beamparticle.imaging.io.read_image`)."""
    import numpy as np

    from beamparticle.imaging.io import IMAGE_SUFFIXES, image_header, read_image

    if not source.exists():
        raise InputError(
            "no such file or directory (expected a photograph, a regions.csv table or a run "
            "directory holding one)",
            key=str(source),
        )
    table = source / "regions.csv" if source.is_dir() else source
    if source.is_dir() and not table.is_file():
        raise InputError(
            "expected a photograph, a regions.csv table or a run directory holding one "
            "(analyze-image, surface_cracking), got a directory without regions.csv",
            key=str(source),
        )
    if table.suffix.lower() == ".csv":
        radii = _table_radii(table)
    else:
        from beamparticle.imaging.pipeline import AnalysisOptions, analyze_cracks

        if source.suffix.lower() in IMAGE_SUFFIXES and image_header(source, page=0).pages > 1:
            raise InputError(
                "holds several pages (a multi-page TIFF or an animated PNG): analyse one "
                "with analyze-image --page N, and compare its run directory",
                key=str(source),
            )
        options = AnalysisOptions(pixel_size=pixel_size)
        grey = read_image(source, max_pixels=max_pixels or MAX_PIXELS)
        options.check_image(grey.shape)
        analysis = analyze_cracks(grey, options, rng=np.random.default_rng(seed))
        radii = analysis.regions.equivalent_radius
    from beamparticle.imaging.statistics import MIN_SAMPLE

    if radii.size < MIN_SAMPLE:
        raise InputError(
            f"expected at least {MIN_SAMPLE} closed regions, got {radii.size}", key=str(source)
        )
    return radii


def compare_cracks(
    a: Annotated[Path, typer.Argument(help="photograph, regions.csv or run directory")],
    b: Annotated[Path, typer.Argument(help="photograph, regions.csv or run directory")],
    pixel_size: Annotated[
        float,
        typer.Option("--pixel-size", help="side of a pixel of photographs (m); 50e-6 = 50 µm"),
    ] = 50e-6,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="run directory (default runs/compare-<A>-<B>-<time>)"),
    ] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace --out")] = False,
    level: Annotated[
        float, typer.Option("--level", help="level of the two-sample test (0.05: 5 %)")
    ] = 0.05,
    confidence: Annotated[
        float, typer.Option("--confidence", help="level of the Weibull intervals")
    ] = 0.95,
    seed: Annotated[int, typer.Option("--seed", help="seed of the Monte Carlo draws")] = 0,
    max_pixels: Annotated[
        int,
        typer.Option("--max-pixels", help="largest photograph read, checked before decoding"),
    ] = MAX_PIXELS,
) -> None:
    """Compare the crack-cell radii of A and B: Weibull fits and a two-sample KS test."""
    import math

    started = time.perf_counter()
    try:
        from beamparticle.imaging.pipeline import PIXEL_SIZE_RANGE

        # checked whether A or B is a photograph or not: a bad value is never ignored
        low, high = PIXEL_SIZE_RANGE
        if not (math.isfinite(pixel_size) and low <= pixel_size <= high):
            raise InputError(
                f"expected a pixel side from {low:g} to {high:g} m, got {pixel_size:g}",
                key="--pixel-size",
            )
        if seed < 0:
            raise InputError(f"expected a non-negative integer, got {seed}", key="--seed")
        if not 0 < level < 1:
            raise InputError(f"expected 0 < level < 1, got {level}", key="--level")
        if not 0 < confidence < 1:
            raise InputError(f"expected 0 < confidence < 1, got {confidence}", key="--confidence")
        from beamparticle.imaging.compare import compare_radii
        from beamparticle.io import RunDirectory, write_csv

        samples = [
            radii_of(path, pixel_size=pixel_size, seed=seed, max_pixels=max_pixels)
            for path in (a, b)
        ]
        comparison = compare_radii(
            *samples, labels=(a.name or str(a), b.name or str(b)), level=level,
            confidence=confidence,
        )  # fmt: skip
        target = (
            out or Path("runs") / f"compare-{a.stem}-{b.stem}-{time.strftime('%Y%m%d-%H%M%S')}"
        )
        with RunDirectory.create(target, overwrite=overwrite, inputs=(a, b)) as run_dir:
            for name, radii in zip(("a", "b"), samples, strict=True):
                write_csv(run_dir.path(f"radii_{name}.csv"), {"equivalent_radius_m": radii})
            comparison.save_figure(run_dir.path("radius_comparison.png"))
            run_dir.write_json(
                "summary.json",
                {
                    "command": "compare-cracks",
                    "a": str(a.absolute()),
                    "b": str(b.absolute()),
                    "pixel_size": pixel_size,
                    "results": comparison.results(),
                    "wall_time_s": time.perf_counter() - started,
                },
            )
    except InputError as error:
        fail(str(error))
    typer.echo(f"compare-cracks: results in {run_dir.final}")
    results = comparison.results()
    for name in ("a", "b"):
        sample = results[name]
        typer.echo(
            f"  {name}: {sample['source']}: n = {sample['n_regions']}, "
            f"weibull_shape = {sample['weibull_shape']:.4g}, "
            f"weibull_scale_m = {sample['weibull_scale_m']:.4g}"
        )
    typer.echo(f"  ks_pvalue = {comparison.ks_pvalue:.4g}")
    typer.echo(f"  {comparison.verdict}")
