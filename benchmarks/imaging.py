"""Benchmark of the crack image analysis: time per stage on photograph-like images.

Run by hand:

    .venv/bin/python benchmarks/imaging.py                     # 1000², 2000², 4000² px
    .venv/bin/python benchmarks/imaging.py --quick             # 1000² px only
    .venv/bin/python benchmarks/imaging.py --methods ridges,otsu,sauvola
    .venv/bin/python benchmarks/imaging.py --photograph        # the 20 Mpx real photograph

For each size it draws a photograph-like surface at 50 µm per pixel
(:func:`~beamparticle.imaging.synthetic.draw_photograph` with the default
:class:`~beamparticle.imaging.synthetic.PhotoLook`: cells of about 5 mm, cracks of
70-150 µm with gaps, mottled texture, air voids, blur, vignette, noise), writes it as a
PNG, then times reading the file, each stage of the analysis with the default options
(and the other thresholds if asked), and writing the run directory (CSV, JSON,
figures). Timings on a shared machine are noisy: each total is also given in CPU time
(the process's own, less sensitive to other jobs), as a ratio to a baseline measured
in the same run (a Gaussian filter, sigma 2 px, of the same image, which scales with
the pixel count like the analysis should), and with the load average before and
after. The target: a 4000 x 4000 px photograph analysed in under 20 s.

``--photograph`` times the whole ``beamparticle analyze-image`` command (reading,
analysis, tables and figures) on a real 20 Mpx photograph (tests/data/real/
slag_IMG0062.jpg, 5472 x 3648 px at 15 µm) in a process of its own, with the process's
peak memory; the baseline is a Gaussian filter of the same image in this process. The
targets: under 60 s and 2 GB.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from beamparticle.imaging import AnalysisOptions, Otsu, Ridges, Sauvola, analyze_cracks, read_image
from beamparticle.imaging.synthetic import draw_photograph, voronoi_tessellation

PIXEL_SIZE = 50e-6
CELL_SPACING = 4e-3  # Poisson-disk seed distance (m): cells of about 5 mm
TARGET_S = 20.0
PHOTOGRAPH = Path(__file__).resolve().parents[1] / "tests" / "data" / "real" / "slag_IMG0062.jpg"
PHOTOGRAPH_PIXEL = 15e-6
PHOTOGRAPH_TARGET_S = 60.0
PHOTOGRAPH_TARGET_GB = 2.0
METHODS = {"ridges": Ridges, "otsu": Otsu, "sauvola": Sauvola}


def photograph_png(side: int, directory: Path, rng):
    """Write a side x side photograph-like image; return its path, cells and drawing time."""
    from skimage import io, util

    extent = (0.0, 0.0, side * PIXEL_SIZE, side * PIXEL_SIZE)
    start = time.perf_counter()
    cells = voronoi_tessellation(extent, min_distance=CELL_SPACING, rng=rng)
    drawn = draw_photograph(cells, pixel_size=PIXEL_SIZE, rng=rng)
    elapsed = time.perf_counter() - start
    path = directory / f"photograph-{side}.png"
    io.imsave(path, util.img_as_ubyte(drawn.image), check_contrast=False)
    return path, cells, elapsed


def baseline(image: np.ndarray) -> float:
    from scipy import ndimage

    start = time.perf_counter()
    ndimage.gaussian_filter(image, 2.0)
    return time.perf_counter() - start


def load() -> str:
    return "/".join(f"{value:.2f}" for value in os.getloadavg())


def run(side: int, directory: Path, rng, methods: list[str]) -> dict:
    path, cells, draw_s = photograph_png(side, directory, rng)
    start = time.perf_counter()
    grey = read_image(path)
    read_s = time.perf_counter() - start
    base = baseline(grey)
    truth = cells.interior.sum()
    print(
        f"\n{side} x {side} px ({side * side / 1e6:.1f} Mpx), {truth} cells inside, drawn in "
        f"{draw_s:.1f} s; baseline (Gaussian filter) {base:.3f} s; load average {load()}"
    )
    header = "".join(f" {name + ' (s)':>13s} {'ratio':>6s}" for name in methods)
    print(f"  {'stage':12s}{header}")
    rows: dict[str, list[float]] = {"read": [read_s] * len(methods)}
    totals = {}
    for column, name in enumerate(methods):
        options = AnalysisOptions(pixel_size=PIXEL_SIZE, threshold=METHODS[name]())
        cpu = time.process_time()
        analysis = analyze_cracks(grey, options, rng=np.random.default_rng(0))
        cpu = time.process_time() - cpu
        start = time.perf_counter()
        with tempfile.TemporaryDirectory() as out:
            analysis.save(out)
        save_s = time.perf_counter() - start
        for stage, seconds in {**analysis.timings, "save": save_s}.items():
            rows.setdefault(stage, [0.0] * len(methods))[column] = seconds
        radii = cells.equivalent_radii[cells.interior]
        found = analysis.regions.equivalent_radius
        totals[name] = {
            "wall": read_s + sum(analysis.timings.values()) + save_s,
            "analysis_cpu": cpu,
            "regions": analysis.regions.count,
            "radius_error": found.mean() / radii.mean() - 1 if found.size else float("nan"),
            "warnings": len(analysis.warnings),
        }
    for stage, seconds in rows.items():
        cells_text = "".join(f" {s:13.2f} {s / base:6.1f}" for s in seconds)
        print(f"  {stage:12s}{cells_text}")
    for name, total in totals.items():
        verdict = "ok" if total["wall"] < TARGET_S else "OVER TARGET"
        print(
            f"  total {name:8s} {total['wall']:6.2f} s wall ({total['wall'] / base:.0f} x "
            f"baseline), analysis {total['analysis_cpu']:.2f} s CPU; {total['regions']} "
            f"regions for {truth} cells, mean radius {total['radius_error']:+.1%}, "
            f"{total['warnings']} warnings: {verdict} (target {TARGET_S:g} s at 4000²)"
        )
    print(f"  load average after: {load()}")
    return {"side": side, "base": base, **{name: t["wall"] for name, t in totals.items()}}


def photograph_run(path: Path = PHOTOGRAPH, pixel: float = PHOTOGRAPH_PIXEL) -> dict:
    """Time the analyze-image command on a real photograph, in a process of its own."""
    import resource
    import subprocess

    grey = read_image(path)
    base = baseline(grey)
    print(
        f"\n{path.name}: {grey.shape[1]} x {grey.shape[0]} px ({grey.size / 1e6:.1f} Mpx) at "
        f"{pixel:g} m; baseline (Gaussian filter) {base:.3f} s; load average {load()}"
    )
    command = Path(sys.executable).with_name("beamparticle")
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        done = subprocess.run(
            [str(command), "analyze-image", str(path), "--pixel-size", f"{pixel:g}",
             "--out", f"{out}/run"],
            capture_output=True, text=True, check=False,
        )  # fmt: skip
        wall = time.perf_counter() - start
        if done.returncode:
            print(done.stderr)
            raise SystemExit(done.returncode)
        import json

        summary = json.loads(Path(out, "run", "summary.json").read_text())
    peak_gb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024 / 1e9
    results = summary["results"]
    print("  stage        seconds  ratio")
    for stage, seconds in summary["timings_s"].items():
        print(f"  {stage:12s} {seconds:7.2f} {seconds / base:6.1f}")
    verdict = "ok" if wall < PHOTOGRAPH_TARGET_S and peak_gb < PHOTOGRAPH_TARGET_GB else "OVER"
    print(
        f"  whole command {wall:.1f} s wall ({wall / base:.0f} x baseline), peak memory "
        f"{peak_gb:.2f} GB: {verdict} (targets {PHOTOGRAPH_TARGET_S:g} s, "
        f"{PHOTOGRAPH_TARGET_GB:g} GB); {results['n_regions']} closed cells, trustworthy "
        f"{results['trustworthy']}; load average after {load()}"
    )
    return {"wall": wall, "peak_gb": peak_gb, "base": base}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1000 x 1000 px only")
    parser.add_argument(
        "--photograph", action="store_true", help="the real 20 Mpx photograph, whole command"
    )
    parser.add_argument(
        "--methods", default="ridges", help="thresholds to time: ridges, otsu, sauvola"
    )
    args = parser.parse_args(argv)
    methods = [name.strip() for name in args.methods.split(",")]
    unknown = sorted(set(methods) - set(METHODS))
    if unknown:
        parser.error(f"--methods: expected ridges, otsu or sauvola, got {', '.join(unknown)}")
    if args.photograph:
        photograph_run()
        return 0
    sides = (1000,) if args.quick else (1000, 2000, 4000)
    rng = np.random.default_rng(2024)
    with tempfile.TemporaryDirectory() as tmp:
        results = [run(side, Path(tmp), rng, methods) for side in sides]
    if len(results) > 1:
        print("\nscaling with the pixel count (time ratio / pixel ratio; 1 = linear):")
        first = results[0]
        for result in results[1:]:
            pixels = (result["side"] / first["side"]) ** 2
            for name in methods:
                print(
                    f"  {first['side']}² -> {result['side']}² {name:8s} "
                    f"{result[name] / first[name] / pixels:.2f}"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
