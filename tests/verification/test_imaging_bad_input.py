"""``beamparticle analyze-image`` on images without cracks and on bad input.

No crack: zero regions, a clear note, exit code 0 and a complete run directory.
Bad input: one line on standard error naming the file or option, exit code 2, no
traceback, nothing written.
"""

import json
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from skimage import io, util
from typer.testing import CliRunner

from beamparticle.cli import full_app


def run_command(*args):
    """The command in a new Python process, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "beamparticle.cli", "analyze-image", *map(str, args)],
        capture_output=True,
        text=True,
        check=False,
    )


def analyze(*args):
    """The command in this process (same code path as the command line, less start-up)."""
    result = CliRunner().invoke(full_app(), ["analyze-image", *map(str, args)])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return SimpleNamespace(returncode=result.exit_code, stdout=result.stdout, stderr=result.stderr)


@pytest.fixture
def crack_image(tmp_path):
    """A 200 x 160 px grid of dark cracks: 12 closed cells inside."""
    grey = np.full((160, 200), 0.8)
    for position in range(20, 200, 30):
        grey[:, position - 1 : position + 2] = 0.2
    for position in range(20, 160, 30):
        grey[position - 1 : position + 2, :] = 0.2
    path = tmp_path / "grid.png"
    io.imsave(path, util.img_as_ubyte(grey), check_contrast=False)
    return path


@pytest.mark.parametrize(
    "surface",
    [
        pytest.param(lambda rng: np.full((120, 150), 0.7), id="uniform"),
        pytest.param(lambda rng: np.clip(0.7 + rng.normal(0, 0.03, (120, 150)), 0, 1), id="noisy"),
        pytest.param(
            lambda rng: np.clip(np.linspace(0.4, 0.9, 150)[None, :] + np.zeros((120, 1)), 0, 1),
            id="gradient",
        ),
    ],
)
def test_image_without_crack_reports_zero_regions(tmp_path, rng, surface):
    path = tmp_path / "plain.png"
    io.imsave(path, util.img_as_ubyte(surface(rng)), check_contrast=False)
    out = tmp_path / "run"
    result = analyze(path, "--out", out, "--threshold", "sauvola")
    assert result.returncode == 0, result.stderr
    assert "no crack found" in result.stdout or "no closed region" in result.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["results"]["n_regions"] == 0
    assert summary["results"]["weibull_shape"] is None
    assert summary["results"]["message"]
    header = (out / "regions.csv").read_text().splitlines()
    assert header == ["label,area_m2,equivalent_radius_m,perimeter_m,centroid_x_m,centroid_y_m"]


def test_otsu_on_uniform_or_noisy_surface_finds_no_crack(tmp_path, rng):
    path = tmp_path / "noisy.png"
    grey = np.clip(0.7 + rng.normal(0, 0.03, (120, 150)), 0, 1)
    io.imsave(path, util.img_as_ubyte(grey), check_contrast=False)
    result = analyze(path, "--out", tmp_path / "run")
    assert result.returncode == 0, result.stderr
    assert "note: no crack found" in result.stdout


def expect_input_error(result, needle, tmp_path, keep):
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ") and needle in lines[0], lines[0]
    assert "Traceback" not in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(keep)


def test_missing_file(tmp_path):
    result = run_command(tmp_path / "nope.png", "--out", tmp_path / "run")
    expect_input_error(result, "nope.png: cannot read the image", tmp_path, [])


def test_empty_file(tmp_path):
    (tmp_path / "empty.png").write_bytes(b"")
    result = run_command(tmp_path / "empty.png", "--out", tmp_path / "run")
    expect_input_error(result, "empty.png: the image file is empty", tmp_path, ["empty.png"])


@pytest.mark.parametrize("name", ["garbage.png", "garbage.jpg", "garbage.tif"])
def test_unreadable_file(tmp_path, name):
    (tmp_path / name).write_bytes(b"this is not an image, only text" * 10)
    result = analyze(tmp_path / name, "--out", tmp_path / "run")
    expect_input_error(result, f"{name}: cannot decode the image", tmp_path, [name])


def test_unsupported_suffix(tmp_path):
    (tmp_path / "cracks.bmp").write_bytes(b"BM")
    result = analyze(tmp_path / "cracks.bmp", "--out", tmp_path / "run")
    expect_input_error(result, "expected a PNG, JPEG or TIFF image", tmp_path, ["cracks.bmp"])


@pytest.mark.parametrize("value", ["0", "-5e-5", "nan", "inf"])
def test_non_positive_pixel_size(tmp_path, crack_image, value):
    command = run_command if value == "0" else analyze
    result = command(crack_image, "--pixel-size", value, "--out", tmp_path / "run")
    expect_input_error(
        result, "--pixel-size: expected a positive pixel size", tmp_path, ["grid.png"]
    )


@pytest.mark.parametrize("radius", ["80px", "0.004"])  # 0.004 m = 80 px of 50 µm
def test_closing_radius_larger_than_the_image(tmp_path, crack_image, radius):
    command = run_command if radius == "80px" else analyze
    result = command(crack_image, "--closing-radius", radius, "--out", tmp_path / "run")
    expect_input_error(
        result, "--closing-radius: expected a closing disk smaller", tmp_path, ["grid.png"]
    )


@pytest.mark.parametrize(
    ("option", "value", "needle"),
    [
        ("--closing-radius", "three", "--closing-radius: expected a size in m"),
        ("--speck-area", "-3px", "--speck-area: expected a non-negative"),
        ("--min-region-area", "1e400px", "--min-region-area: expected a non-negative"),
        ("--confidence", "1.5", "--confidence: expected 0 < confidence < 1"),
        ("--ks-samples", "-1", "--ks-samples: expected a non-negative integer"),
        ("--sauvola-window", "5000px", "--sauvola-window: expected a window smaller"),
        ("--crop", "0 0 500 10", "--crop: expected 0 <= left < right <= 200"),
        ("--seed", "-1", "--seed: expected a non-negative integer"),
    ],
)
def test_bad_option(tmp_path, crack_image, option, value, needle):
    extra = ["--threshold", "sauvola"] if option == "--sauvola-window" else []
    result = analyze(crack_image, option, *value.split(), *extra, "--out", tmp_path / "run")
    expect_input_error(result, needle, tmp_path, ["grid.png"])


def test_existing_run_directory_is_kept(tmp_path, crack_image):
    out = tmp_path / "run"
    assert analyze(crack_image, "--out", out).returncode == 0
    before = (out / "summary.json").read_text()
    result = analyze(crack_image, "--out", out, "--closing-radius", "2px")
    expect_input_error(result, "directory exists and is not empty", tmp_path, ["grid.png", "run"])
    assert (out / "summary.json").read_text() == before
    assert (
        analyze(crack_image, "--out", out, "--closing-radius", "2px", "--overwrite").returncode
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["options"]["closing_radius_px"] == 2


# ---- issue 13: pixel size, errors found before anything is created, single notes ----


@pytest.mark.parametrize("value", ["1e-300", "1e6", "2e-7", "0.05"])
def test_implausible_pixel_size(tmp_path, crack_image, value):
    command = run_command if value == "1e-300" else analyze  # once as a user runs it
    result = command(crack_image, "--pixel-size", value, "--out", tmp_path / "run")
    expect_input_error(
        result, "--pixel-size: expected a pixel size from 1e-06 to 0.01 m", tmp_path, ["grid.png"]
    )


def test_the_assumed_pixel_size_is_said_and_recorded(tmp_path, crack_image):
    out = tmp_path / "run"
    result = analyze(crack_image, "--out", out, "--ks-samples", "0")
    assert result.returncode == 0, result.stderr
    assert "--pixel-size not given: assuming 5e-05 m per pixel" in result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["pixel_size_given"] is False and summary["options"]["pixel_size_m"] == 5e-5
    given = analyze(crack_image, "--pixel-size", "5e-5", "--out", tmp_path / "given")
    assert "assuming" not in given.stderr


@pytest.mark.parametrize(
    ("option", "needle"),
    [
        (["--crop", "0", "0", "500", "100"], "--crop: expected 0 <= left < right <= 200"),
        (["--crop", "150", "0", "100", "100"], "--crop: expected 0 <= left < right"),
        (["--closing-radius", "100px"], "--closing-radius: expected a closing disk smaller"),
        (["--crack-width", "1e-4", "0.1"], "--crack-width: expected cracks narrower"),
    ],
)
def test_options_wrong_for_the_image_create_nothing(tmp_path, crack_image, option, needle):
    """Checked against the image before the run directory's parents are created."""
    out = tmp_path / "deep" / "er" / "run"
    command = run_command if option[0] == "--crop" and option[1] == "0" else analyze
    result = command(crack_image, *option, "--pixel-size", "5e-5", "--out", out)
    expect_input_error(result, needle, tmp_path, ["grid.png"])
    assert result.stderr.startswith("error: ")  # no blank line, no progress bar before


def test_no_crack_is_said_once(tmp_path):
    path = tmp_path / "plain.png"
    io.imsave(path, util.img_as_ubyte(np.full((120, 150), 0.7)), check_contrast=False)
    result = run_command(path, "--pixel-size", "5e-5", "--out", tmp_path / "run")
    assert result.returncode == 0, result.stderr
    assert (result.stdout + result.stderr).count("no crack found") == 1


def test_pure_noise_gives_no_confident_fit(tmp_path, rng):
    path = tmp_path / "noise.png"
    noise = np.clip(0.6 + rng.normal(0, 0.1, (300, 300)), 0, 1)
    io.imsave(path, util.img_as_ubyte(noise), check_contrast=False)
    default = analyze(path, "--pixel-size", "5e-5", "--out", tmp_path / "ridges")
    assert default.returncode == 0 and "no crack found" in default.stdout
    otsu = analyze(path, "--pixel-size", "5e-5", "--threshold", "otsu", "--out", tmp_path / "otsu")
    assert otsu.returncode == 0, otsu.stderr
    summary = json.loads((tmp_path / "otsu" / "summary.json").read_text())
    # Otsu calls half the noise crack; no part of it is long and thin enough to stay
    assert summary["results"]["n_regions"] == 0
    assert summary["results"]["fragments_removed"] > 100


def test_a_rejected_weibull_law_is_a_warning(tmp_path):
    """Two populations of square cells, 1 mm and 3 mm: the KS test rejects one law."""
    from beamparticle.imaging import render_cracks

    small = np.arange(0.001, 0.0151, 0.001)
    large = np.arange(0.018, 0.0301, 0.003)
    xs = np.concatenate([small, large])
    segments = [[[x, 0.0], [x, 0.02]] for x in xs] + [
        [[0.0, y], [0.031, y]] for y in np.arange(0.001, 0.0191, 0.001)
    ]
    grey = render_cracks(
        np.array(segments), np.full(len(segments), 1e-4), pixel_size=5e-5,
        extent=(0.0, 0.0, 0.031, 0.02),
    )  # fmt: skip
    path = tmp_path / "two-sizes.png"
    io.imsave(path, util.img_as_ubyte(grey), check_contrast=False)
    result = analyze(path, "--pixel-size", "5e-5", "--out", tmp_path / "run")
    assert result.returncode == 0, result.stderr
    assert "warning: the Kolmogorov-Smirnov test rejects the Weibull law at 5%" in result.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["results"]["ks_pvalue"] < 0.05
