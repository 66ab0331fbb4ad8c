"""The unnotched reference beam in the FE model is followed past its peak by Newton.

An unnotched beam of uniform material on a symmetric mesh damages over a wide zone at
its bottom before the peak; where that damage must localise, the path bifurcates and
Newton fails (at 2 mm elements), and the IMPL-EX steps that took over raised the peak.
The weakened centre column (``mesh.centre_damage``, 1 % by default) places the crack at
mid-span: the path is then followed by Newton, under the crack opening and then the
energy released, through the peak and the snap-back to the stop force, without IMPL-EX.
Both runs are the example study unnotched at its 2 mm elements (slow: 2-3 min each).
"""

import json

import pytest

from tests.cli_helpers import EXAMPLES, beamparticle

pytestmark = pytest.mark.slow


def unnotched(tmp_path, centre_damage: float) -> dict:
    text = (EXAMPLES / "mazars_bending.toml").read_text()
    text = text.replace("notch_depth = 0.05", "notch_depth = 0.0")
    text = text.replace("[mesh]\n", f"[mesh]\ncentre_damage = {centre_damage}\n")
    study = tmp_path / f"unnotched-{centre_damage}.toml"
    study.write_text(text)
    out = tmp_path / f"run-{centre_damage}"
    result = beamparticle("run", study, "--out", out)
    assert result.returncode == 0, result.stderr
    return json.loads((out / "summary.json").read_text())["results"]


def test_the_weakened_centre_lets_newton_follow_the_peak(tmp_path):
    results = unnotched(tmp_path, 0.01)
    assert "implex_from" not in results["solver"], results["stop_detail"]
    assert results["stop_reason"] == "force_fraction"
    assert results["final_force_N"] < 0.05 * results["peak_force_N"]
    # the energy balance holds to the end: work = dissipated + stored
    stages = results["stages"]
    stored = stages[-1]["free_energy_J"]
    dissipated = sum(stage["dissipated_energy_J"] for stage in stages)
    assert results["external_work_J"] == pytest.approx(dissipated + stored, rel=0.01)


def test_without_it_newton_fails_where_the_damage_localises(tmp_path):
    results = unnotched(tmp_path, 0.0)
    assert "implex_from" in results["solver"]
