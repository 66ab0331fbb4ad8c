"""The fracture example studies run through the command line in quick mode."""

import json

import numpy as np
import pytest

from beamparticle.io import read_csv
from tests.cli_helpers import EXAMPLES, beamparticle


def run_example(name, out):
    result = beamparticle("run", EXAMPLES / f"{name}.toml", "--quick", "--out", out)
    assert result.returncode == 0, result.stderr
    return json.loads((out / "summary.json").read_text())["results"]


@pytest.mark.parametrize("name", ["three_point_bending", "notched_bending", "drying_bending"])
def test_bending_examples(tmp_path, name):
    results = run_example(name, tmp_path / name)
    for key in (
        "peak_force_N",
        "displacement_at_peak_m",
        "n_broken_beams",
        "n_events",
        "energy_balance_error",
        "stop_reason",
    ):
        assert key in results
    assert results["energy_balance_error"] < 0.01
    assert results["peak_force_N"] > 0
    curve = read_csv(tmp_path / name / "force_displacement.csv")
    assert set(curve) == {"displacement_m", "force_N"}
    # the curve runs through the stable events (not the states inside an avalanche)
    assert len(curve["force_N"]) == results["n_curve_points"] <= results["n_events"]
    assert np.max(curve["force_N"]) == pytest.approx(results["peak_force_N"])
    for figure in ("force_displacement.png", "crack_pattern.png", "final.vtu", "peak.vtu"):
        assert (tmp_path / name / figure).stat().st_size > 0
    if name == "drying_bending":
        assert results["n_broken_shrinkage"] > 0
        assert (tmp_path / name / "after_shrinkage.vtu").exists()


def test_drying_coupled_bending_example(tmp_path):
    results = run_example("drying_bending_fe", tmp_path / "fe")
    assert results["n_broken_shrinkage"] > 0
    assert (tmp_path / "fe" / "drying" / "mass_loss.csv").exists()


def test_uniaxial_tension_localises_one_crack(tmp_path):
    results = run_example("uniaxial_tension", tmp_path / "t")
    assert results["stop_reason"] == "force_fraction"
    assert results["crack_height_coverage"] > 0.9
    assert results["crack_band_width_m"] < 4 * 0.004  # quick mode: 4 mm cells
    # a crack through the section: its broken facets are a path across its height, at
    # least as long, and one crack (not a band of them) is not three times as long
    assert 1.0 <= results["crack_facets_over_section"] < 3.0
    # its projection covers the section at least once, and its facets are no more
    # inclined to the section, on the whole, than facets of random directions
    assert results["crack_projected_over_section"] >= 0.95
    assert 1.0 <= results["crack_tortuosity"] < np.pi / 2


def test_demo_study_is_the_coupled_drying_and_bending(tmp_path):
    results = run_example("demo", tmp_path / "demo")
    assert results["n_broken_shrinkage"] > 0 and results["peak_force_N"] > 0
