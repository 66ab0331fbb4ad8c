"""The ``beamparticle train-segmenter`` command: a crack segmenter learnt from labelled images."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from beamparticle.errors import InputError
from beamparticle.terminal import fail


def _pairs(paths: list[Path]) -> list[tuple[Path, Path]]:
    if len(paths) < 2 or len(paths) % 2:
        raise InputError(
            f"expected IMAGE LABELS pairs (an even number of files), got {len(paths)} file(s)",
            key="IMAGE LABELS",
        )
    return list(zip(paths[::2], paths[1::2], strict=True))


def _check_target(out: Path, *, overwrite: bool, inputs: list[Path]) -> None:
    """Refuse an --out that is an input, or a file this command did not write."""
    from beamparticle.imaging.segmenter import is_segmenter_file

    resolved = out.resolve()
    if any(resolved == path.resolve() for path in inputs):
        raise InputError("is an input of this command: choose another --out", key=str(out))
    if out.is_dir():
        raise InputError(
            "expected a file to write the segmenter to, got a directory", key=str(out)
        )
    if out.exists():
        if not overwrite:
            raise InputError("exists: --overwrite replaces a segmenter file", key=str(out))
        if not is_segmenter_file(out):
            raise InputError(
                "exists and is not a segmenter file: not replaced (choose another --out)",
                key=str(out),
            )
    if not out.parent.is_dir():
        raise InputError("its folder does not exist", key=str(out))


def train_segmenter(
    files: Annotated[
        list[Path],
        typer.Argument(
            help="IMAGE LABELS pairs: a photograph and its labels (black crack, white not "
            "crack, grey or transparent unlabelled), as many pairs as wanted"
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="the segmenter file written")],
    pixel_size: Annotated[
        float | None,
        typer.Option("--pixel-size", help="side of a pixel of the images (m); 50e-6 if not given"),
    ] = None,
    held_out: Annotated[
        float,
        typer.Option("--held-out", help="share of blocks held out to score the segmenter"),
    ] = 0.25,
    trees: Annotated[int, typer.Option("--trees", help="trees of the random forest")] = 50,
    seed: Annotated[int, typer.Option("--seed", help="seed of the sampling and the forest")] = 0,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace --out if it is a segmenter file")
    ] = False,
) -> None:
    """Learn a crack segmenter from labelled photographs, for analyze-image --segmenter."""
    import numpy as np

    from beamparticle.imaging.io import read_image
    from beamparticle.imaging.pipeline import DEFAULT_PIXEL_SIZE, PIXEL_SIZE_RANGE
    from beamparticle.imaging.segmenter import read_labels
    from beamparticle.imaging.segmenter import train_segmenter as train

    started = time.perf_counter()
    try:
        pairs = _pairs(files)
        dx = DEFAULT_PIXEL_SIZE if pixel_size is None else pixel_size
        low, high = PIXEL_SIZE_RANGE
        if not low <= dx <= high:
            raise InputError(
                f"expected a pixel size from {low:g} to {high:g} m, got {dx:g}", key="--pixel-size"
            )
        if seed < 0:
            raise InputError(f"expected a non-negative integer, got {seed}", key="--seed")
        if not 0 <= held_out < 1:
            raise InputError(f"expected 0 <= held-out share < 1, got {held_out}", key="--held-out")
        if trees < 1:
            raise InputError(f"expected a positive number of trees, got {trees}", key="--trees")
        _check_target(out, overwrite=overwrite, inputs=list(files))
        images, labels = [], []
        for image, label in pairs:
            grey = read_image(image)
            images.append(grey)
            labels.append(read_labels(label, shape=grey.shape))
        typer.echo(f"training on {len(pairs)} labelled image(s)...", err=True)
        segmenter = train(
            images,
            labels,
            pixel_size=dx,
            held_out=held_out,
            trees=trees,
            rng=np.random.default_rng(seed),
            names=tuple(f"{image.name} + {label.name}" for image, label in pairs),
        )
        segmenter.save(out)
    except InputError as error:
        fail(str(error) if error.key is None else f"{_option(error.key)}: {error.detail}")
    typer.echo(f"train-segmenter: {out} ({time.perf_counter() - started:.1f} s)")
    if segmenter.score is None:
        typer.echo("  no block held out: no score")
        return
    score = segmenter.score
    typer.echo(f"  held-out pixels = {score.pixels}")
    for name in ("accuracy", "balanced_accuracy", "crack_precision", "crack_recall", "crack_f1"):
        typer.echo(f"  {name} = {getattr(score, name):.4f}")


def _option(key: str) -> str:
    return f"--{key.replace('_', '-')}" if key in ("held_out", "trees") else key
