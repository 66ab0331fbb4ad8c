"""The crack analysis on the real photographs of tests/data/real/, with the defaults.

For each photograph: the figure of its detected cracks (over the photograph, what is not
the specimen's face in blue) and of its closed cells, written to docs/figures/, and a
line of results. Then the trainable segmenter: learnt from the authors' mask of the slag
face, and from scribbles on the left half of the 20 Mpx slag photograph
(examples/make_scribbles.py), applied to its right half.

    python examples/real_photographs.py   # about 3 minutes on 2 cores
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from beamparticle.imaging import AnalysisOptions, analyze_cracks, read_image
from beamparticle.imaging.segmenter import Labels, Trained, read_labels, train_segmenter

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT / "tests" / "data" / "real"
FIGURES = ROOT / "docs" / "figures"

#: name, file, pixel size (m), what is right
PHOTOGRAPHS = [
    ("craquelure", "craquelure_ge230.jpg", 50e-6, "140-220 cells (authors' skeleton: 163)"),
    ("craquelure, authors' skeleton", "craquelure_ge230_authors_skeleton.png", 50e-6, "about 163"),
    ("slag face", "slag_WG2_470_photo.png", 50e-6, "no closed cell"),
    ("slag face, authors' mask", "slag_WG2_470_crack_mask.png", 50e-6, "no closed cell"),
    ("slag surface, 20 Mpx", "slag_IMG0062.jpg", 15e-6, "no closed cell"),
]


def _picture(result, what: str, step: int) -> np.ndarray:
    """An RGB picture of `result`: its skeleton over the grey image, or its cells."""
    from scipy import ndimage

    grey = result.grey[::step, ::step]
    outside = result.outside[::step, ::step]
    lines = ndimage.binary_dilation(result.skeleton, iterations=max(1, step // 2))[::step, ::step]
    if what == "cracks":
        picture = np.repeat(grey[..., None], 3, axis=2)
        picture[outside] = 0.5 * picture[outside] + [0.1, 0.2, 0.45]
    else:
        colours = np.random.default_rng(0).uniform(0.35, 0.95, (result.regions.count + 1, 3))
        colours[0] = 0.92
        picture = colours[result.regions.labels[::step, ::step]]
        picture[outside] = (0.2, 0.4, 0.9)
    picture[lines] = (0.9, 0.05, 0.05) if what == "cracks" else (0.0, 0.0, 0.0)
    return picture


def figure(results: list, titles: list[str], path: Path) -> None:
    """Cracks and cells of each result side by side, one row each."""
    from beamparticle.io.figures import new_figure, save_figure

    rows = len(results)
    aspect = max(r.grey.shape[0] / r.grey.shape[1] for r in results)
    figure, _ = new_figure(9.0, 4.5 * aspect * rows + 0.4)
    figure.clear()
    for row, (result, title) in enumerate(zip(results, titles, strict=True)):
        step = math.ceil(max(result.grey.shape) / 600)
        rows_mm, cols_mm = (n * result.options.pixel_size * 1e3 for n in result.grey.shape)
        for column, what in enumerate(("cracks", "cells")):
            axes = figure.add_subplot(rows, 2, 2 * row + column + 1)
            axes.imshow(_picture(result, what, step), extent=(0, cols_mm, 0, rows_mm))
            axes.set_xlabel("x (mm)")
            if what == "cracks":
                axes.set_title(f"{title}: cracks", fontsize=9)
            else:
                trust = "" if result.quality.trustworthy else ", not trustworthy"
                axes.set_title(f"{result.regions.count} closed cells{trust}", fontsize=9)
    figure.tight_layout()
    save_figure(figure, path, dpi=100)
    from PIL import Image

    # a palette of 256 colours: a third of the file, the same picture to the eye
    Image.open(path).convert("RGB").quantize(256).save(path, optimize=True)


def main() -> None:
    FIGURES.mkdir(parents=True, exist_ok=True)
    print(f"{'photograph':32s} {'cells':>6s} {'mean r (mm)':>11s} trustworthy  issues  time")
    results = {}
    for name, file, pixel, right in PHOTOGRAPHS:
        start = time.perf_counter()
        result = analyze_cracks(read_image(REAL / file), AnalysisOptions(pixel_size=pixel))
        took = time.perf_counter() - start
        radius = result.regions.equivalent_radius
        mean = f"{radius.mean() * 1e3:.2f}" if radius.size else "-"
        issues = ",".join(i.code for i in result.quality.issues) or "-"
        print(
            f"{name:32s} {result.regions.count:6d} {mean:>11s} {result.quality.trustworthy!s:11s} "
            f"{issues}  {took:.1f} s   (right: {right})"
        )
        results[name] = result
    figure(
        [results["craquelure"], results["craquelure, authors' skeleton"]],
        ["Craquelure ge230", "Its authors' skeleton"],
        FIGURES / "real_craquelure.png",
    )
    figure(
        [results["slag face"], results["slag face, authors' mask"]],
        ["Slag face WG2 470", "Its authors' mask"],
        FIGURES / "real_slag_face.png",
    )
    figure(
        [results["slag surface, 20 Mpx"]],
        ["Slag surface IMG0062"],
        FIGURES / "real_slag_surface.png",
    )

    # the segmenter: the slag face's mask, held-out blocks
    grey = read_image(REAL / "slag_WG2_470_photo.png")
    labels = read_labels(REAL / "slag_WG2_470_crack_mask.png", shape=grey.shape)
    face = train_segmenter([grey], [labels], pixel_size=50e-6, rng=np.random.default_rng(0))
    print(f"\nsegmenter on the slag face's mask, held out: {face.score.describe()}")
    # scribbles on the left half of the 20 Mpx photograph, applied to its right half
    photo = read_image(REAL / "slag_IMG0062.jpg")
    scribbles = read_labels(REAL / "slag_IMG0062_scribbles.png", shape=photo.shape)
    half = photo.shape[1] // 2
    left = (slice(None), slice(0, half))
    surface = train_segmenter(
        [photo[left]],
        [Labels(scribbles.crack[left], scribbles.surface[left])],
        pixel_size=15e-6,
        rng=np.random.default_rng(0),
    )
    print(f"segmenter on the scribbles, held out: {surface.score.describe()}")
    right = photo[:, half:]
    compared = []
    for name, options in (("ridge filter", {}), ("segmenter", {"threshold": Trained(surface)})):
        result = analyze_cracks(right, AnalysisOptions(pixel_size=15e-6, **options))
        length = result.skeleton.sum() * 15e-6 * 1e3
        print(
            f"right half, {name}: {result.regions.count} closed cells, {length:.0f} mm of "
            f"crack lines, trustworthy {result.quality.trustworthy}"
        )
        compared.append(result)
    figure(
        compared,
        ["Right half, ridge filter", "Right half, segmenter (scribbles)"],
        FIGURES / "real_segmenter.png",
    )


if __name__ == "__main__":
    main()
