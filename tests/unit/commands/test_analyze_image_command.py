"""The analyze-image command: options reach the pipeline, outputs land in the run directory."""

import json

import numpy as np
import pytest
from skimage import io, util
from typer.testing import CliRunner

from beamparticle.cli import full_app
from beamparticle.imaging import render_cracks


@pytest.fixture
def image_file(tmp_path):
    lines = np.array(
        [[[x, 0.0], [x, 0.012]] for x in (0.002, 0.0055, 0.009, 0.0125)]
        + [[[0.0, y], [0.015, y]] for y in (0.002, 0.0055, 0.0095)]
    )
    grey = render_cracks(
        lines, np.full(len(lines), 2e-4), pixel_size=1e-4, extent=(0, 0, 0.015, 0.012)
    )
    path = tmp_path / "cells.png"
    io.imsave(path, util.img_as_ubyte(grey), check_contrast=False)
    return path


def invoke(*args):
    return CliRunner().invoke(full_app(), ["analyze-image", *map(str, args)])


def test_default_run_directory_is_named_after_the_image(image_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke(image_file, "--pixel-size", "1e-4", "--ks-samples", "0")
    assert result.exit_code == 0, result.output
    runs = list((tmp_path / "runs").iterdir())
    assert len(runs) == 1 and runs[0].name.startswith("cells-analysis-")
    summary = json.loads((runs[0] / "summary.json").read_text())
    assert summary["command"] == "analyze-image" and summary["seed"] == 0
    assert summary["results"]["n_regions"] == 6
    assert summary["wall_time_s"] > 0
    assert "n_regions = 6" in result.stdout


def test_options_are_passed_and_recorded(image_file, tmp_path):
    out = tmp_path / "run"
    result = invoke(
        image_file,
        "--pixel-size",
        "1e-4",
        "--out",
        out,
        "--threshold",
        "sauvola",
        "--sauvola-window",
        "3e-3",
        "--closing-radius",
        "2e-4",
        "--speck-area",
        "5px",
        "--min-region-area",
        "1e-6",
        "--confidence",
        "0.9",
        "--ks-samples",
        "9",
        "--seed",
        "4",
        "--no-figures",
        "--crop",
        "0",
        "0",
        "150",
        "100",
    )
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    options = summary["options"]
    assert options["threshold"]["method"] == "sauvola" and options["threshold"]["window_px"] == 31
    assert options["closing_radius_px"] == 2 and options["closing_radius_given"] == "0.0002 m"
    assert options["speck_area_px2"] == 5 and options["min_region_area_px2"] == pytest.approx(100)
    assert options["confidence"] == 0.9 and options["ks_samples"] == 9
    assert options["crop"] == [0, 0, 150, 100]
    assert summary["seed"] == 4 and summary["results"]["weibull_confidence"] == 0.9
    # both in (x, y) order: width then height
    assert summary["results"]["image_pixels"] == [150, 100]
    assert summary["results"]["image_size_m"] == pytest.approx([150e-4, 100e-4])
    assert not list(out.glob("*.png"))


def test_bootstrap_intervals_from_the_command_line(image_file, tmp_path):
    out = tmp_path / "run"
    result = invoke(
        image_file,
        "--pixel-size",
        "1e-4",
        "--out",
        out,
        "--intervals",
        "bootstrap",
        "--bootstrap-samples",
        "20",
        "--ks-samples",
        "0",
    )
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["options"]["intervals"]["n_resamples"] == 20


def test_unknown_threshold_method_is_a_usage_error(image_file, tmp_path):
    result = invoke(image_file, "--threshold", "magic", "--out", tmp_path / "run")
    assert result.exit_code == 2
    assert not (tmp_path / "run").exists()


def test_ridge_options_and_the_quality_report(image_file, tmp_path):
    out = tmp_path / "run"
    options = (
        "--crack-width 1px 4e-4 --background-scale 20px --low-contrast 0.05 "
        "--void-diameter 0 --spur-length 2px --bridge-length 5e-4 --bridge-angle 20 "
        "--min-crack-length 2e-3 --texture-window 30px --face whole"
    )
    result = invoke(
        image_file, "--pixel-size", "1e-4", "--out", out, *options.split(), "--ks-samples", "0"
    )
    assert result.exit_code == 0, result.output
    options = json.loads((out / "summary.json").read_text())["options"]
    threshold = options["threshold"]
    assert threshold["method"] == "ridges" and threshold["low_contrast"] == 0.05
    assert options["crack_width_m"] == pytest.approx([1e-4, 4e-4])
    assert options["crack_width_given"] == ["1px", "0.0004 m"]
    assert threshold["background_scale_m"] == pytest.approx(2e-3)
    assert threshold["texture_window_m"] == pytest.approx(3e-3) and threshold["above_texture"]
    assert options["min_crack_length_px"] == pytest.approx(20)
    assert options["face"] == {"method": "whole"}
    assert options["void_diameter_px"] == 0 and options["spur_length_px"] == 2
    assert options["bridge_length_px"] == pytest.approx(5) and options["bridge_angle_deg"] == 20
    results = json.loads((out / "summary.json").read_text())["results"]
    for key in ("crack_area_fraction", "dangling_end_density_per_m2", "boundary_share"):
        assert f"{key} = " in result.stdout and results[key] is not None
    assert results["warnings"] == [] and "warning" not in result.stderr
    assert results["trustworthy"] is True and results["quality_issues"] == []
    assert "trustworthy = True" in result.stdout


def test_size_helps_give_the_defaults():
    from beamparticle.commands.analyze_image import _size_help
    from beamparticle.imaging.pipeline import AnalysisOptions

    assert _size_help("bridge_length", "gap").endswith(
        f"(default {AnalysisOptions().bridge_length:g} m)"
    )
    assert _size_help("min_region_area", "cell").endswith(
        f"(default {AnalysisOptions().min_region_area:g} m2)"
    )
    assert _size_help("closing_radius", "disk").endswith("(default the threshold's own)")
