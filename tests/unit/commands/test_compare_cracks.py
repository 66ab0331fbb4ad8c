"""compare-cracks: one Weibull law is not told from itself beyond the test's rate, shapes 4
and 8 are told apart; the command writes its summary, figure and tables, or fails in one
line."""

import json

import numpy as np
import pytest
from scipy import stats

from beamparticle.imaging.compare import compare_radii
from beamparticle.io import write_csv
from tests.cli_helpers import EXAMPLES, beamparticle_in_process

SCALE = 2e-3  # m: a crack cell of a few mm, as on the reference study's photographs
N = 200  # regions of one photograph


def weibull(shape, rng, n=N):
    return stats.weibull_min.rvs(shape, scale=SCALE, size=n, random_state=rng)


def test_samples_of_one_law_are_not_distinguished_beyond_the_stated_rate():
    rng = np.random.default_rng(0)
    pairs = 300
    wrong = sum(
        compare_radii(weibull(4.0, rng), weibull(4.0, rng)).distinguishable for _ in range(pairs)
    )
    # at most the 5 % rate, plus three binomial standard deviations
    assert wrong / pairs <= 0.05 + 3 * np.sqrt(0.05 * 0.95 / pairs)


def test_samples_of_shapes_4_and_8_are_distinguished():
    rng = np.random.default_rng(1)
    pairs = 100
    found = sum(
        compare_radii(weibull(4.0, rng), weibull(8.0, rng)).distinguishable for _ in range(pairs)
    )
    assert found / pairs >= 0.95
    comparison = compare_radii(weibull(4.0, rng), weibull(8.0, rng))
    low, high = comparison.fits[0].shape_interval
    assert low < 4.0 < high and comparison.fits[1].shape_interval[0] > high


def write_regions(directory, radii):
    directory.mkdir()
    write_csv(directory / "regions.csv", {"equivalent_radius_m": radii})
    return directory


def test_the_command_compares_two_run_directories(tmp_path):
    rng = np.random.default_rng(2)
    a = write_regions(tmp_path / "photo", weibull(4.0, rng))
    b = write_regions(tmp_path / "simulation", weibull(8.0, rng))
    out = tmp_path / "out"
    result = beamparticle_in_process("compare-cracks", a, b, "--out", out)
    assert result.returncode == 0, result.stderr
    assert "distinguishable at 5%" in result.stdout and "not distinguishable" not in result.stdout
    summary = json.loads((out / "summary.json").read_text())["results"]
    assert summary["ks_pvalue"] < 0.05 and summary["distinguishable"] is True
    for name in ("a", "b"):
        assert len(summary[name]["weibull_shape_interval"]) == 2
        assert summary[name]["n_regions"] == N
    assert summary["a"]["source"] == "photo"
    for name in ("radius_comparison.png", "radii_a.csv", "radii_b.csv"):
        assert (out / name).is_file()


def test_a_photograph_against_its_own_analysis_is_not_distinguished(tmp_path):
    photo = EXAMPLES / "images" / "drying_cracks.png"
    first = tmp_path / "analysis"
    result = beamparticle_in_process(
        "analyze-image", photo, "--pixel-size", "50e-6", "--ks-samples", "0", "--no-figures",
        "--out", first,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    out = tmp_path / "out"
    result = beamparticle_in_process("compare-cracks", photo, first, "--out", out)
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())["results"]
    assert summary["ks_pvalue"] == pytest.approx(1.0) and summary["distinguishable"] is False


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda tmp: tmp / "missing", "missing"),
        (lambda tmp: (tmp / "empty").mkdir() or tmp / "empty", "without regions.csv"),
        (lambda tmp: write_regions(tmp / "few", [1e-3, 2e-3]), "at least 3"),
    ],
)
def test_bad_sources_exit_2_in_one_line_with_nothing_written(tmp_path, make, needle):
    good = write_regions(tmp_path / "good", weibull(4.0, np.random.default_rng(3)))
    out = tmp_path / "out"
    result = beamparticle_in_process("compare-cracks", make(tmp_path), good, "--out", out)
    assert result.returncode == 2
    assert needle in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists()
