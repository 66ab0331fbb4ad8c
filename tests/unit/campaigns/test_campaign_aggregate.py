"""Aggregation of synthetic realizations: cases.csv and the verdicts against hand values."""

import json
import math

import numpy as np
import pytest

from beamparticle.campaigns.aggregate import aggregate
from beamparticle.campaigns.outputs import case_columns, curve_columns
from beamparticle.campaigns.realization import Realization, RealizationOutcome
from beamparticle.campaigns.schema import Statement
from beamparticle.campaigns.verdicts import check_statement
from beamparticle.io.tables import write_csv

T_2 = 4.302653  # Student's t at 0.975, 2 degrees of freedom


def fake_run(folder, seed, peak, at_peak, *, tail=0.0, cracks=None, status="computed"):
    """A run directory with a triangle curve to `peak` at `at_peak` and a flat tail."""
    folder.mkdir(parents=True)
    results = {"peak_force_N": peak, "displacement_at_peak_m": at_peak, "stop_reason": "mech"}
    results.update(cracks or {})
    (folder / "summary.json").write_text(json.dumps({"results": results, "config": {}}))
    u = [0.0, at_peak, at_peak, at_peak + tail]
    force = [0.0, peak, 0.1 * peak, 0.1 * peak]
    write_csv(folder / "force_displacement.csv", {"displacement_m": u, "force_N": force})
    realization = Realization("g", "c", "m", seed, None, False, folder)
    return RealizationOutcome(realization, status, "boom" if status == "failed" else "")


@pytest.fixture
def statistics(tmp_path):
    plain = [
        fake_run(tmp_path / f"plain{s}", s, p, 1e-4, cracks={"drying_cracks_top_count": c})
        for s, p, c in ((1, 3000.0, 2), (2, 4000.0, 4), (3, 5000.0, float("nan")))
    ]
    weak = [
        fake_run(tmp_path / f"weak{s}", s, 0.4 * p, 5e-5, tail=1e-4)
        for s, p in ((1, 3000.0), (2, 4000.0), (3, 5000.0))
    ]
    weak.append(fake_run(tmp_path / "weak4", 4, 1.0, 1e-5, status="failed"))
    return aggregate([("plain", "m", plain), ("weak", "m", weak)], "plain")


def test_cases_table_by_hand(statistics):
    table = case_columns(statistics)
    assert list(table["case"]) == ["plain", "weak"]
    assert list(table["n"]) == [3, 3] and list(table["n_failed"]) == [0, 1]
    assert table["peak_force_mean_N"][0] == 4000.0
    assert table["peak_force_std_N"][0] == pytest.approx(1000.0)
    half = T_2 * 1000.0 / math.sqrt(3)
    assert table["peak_force_low_N"][0] == pytest.approx(4000.0 - half, rel=1e-6)
    assert table["peak_force_high_N"][0] == pytest.approx(4000.0 + half, rel=1e-6)
    # paired by seed: weak is 0.4 of plain on every seed, whatever the scatter
    assert table["peak_force_ratio"][1] == pytest.approx(0.4)
    assert table["peak_force_ratio_high"][1] - table["peak_force_ratio_low"][1] < 1e-12
    # work: the triangle 0.5 F u, then the tail at 0.1 F
    assert table["work_mean_J"][0] == pytest.approx(0.5 * 4000.0 * 1e-4)
    tail = 0.5 * 0.4 * 4000.0 * 5e-5 + 0.04 * 4000.0 * 1e-4
    assert table["work_mean_J"][1] == pytest.approx(tail)
    assert table["ductility_mean"][0] == pytest.approx(1.0)
    assert table["ductility_mean"][1] == pytest.approx(1 + 0.1 * 1e-4 / (0.5 * 5e-5))
    assert table["drying_cracks_top_count_mean"][0] == 3.0  # nan left out
    assert math.isnan(table["drying_cracks_top_count_mean"][1])
    assert table["stop_reasons"][0] == "mech:3"


def test_mean_curves_table(statistics):
    table = curve_columns(statistics)
    rows = table["case"] == "plain"
    assert rows.sum() == 201
    s = np.asarray(table["arc_length"][rows], float)
    force = np.asarray(table["force_mean_N"][rows], float)
    assert list(table["count"][rows][:2]) == [3, 3]
    # on the loading lines of slopes k = 0.75, 1, 1.25 (scaled by 1e-4 m and 4000 N) a
    # length s is the point (s, k s) / sqrt(1 + k^2)
    expected = np.mean([4000.0 * k * s[1] / math.sqrt(1 + k**2) for k in (0.75, 1.0, 1.25)])
    assert force[1] == pytest.approx(expected, rel=1e-12)


def statement(**fields):
    return Statement(text="t", case="weak", against="plain", **fields)


@pytest.mark.parametrize(
    ("fields", "verdict"),
    [
        ({"kind": "ratio", "value": 0.4}, "consistent"),
        ({"kind": "ratio", "value": 0.45}, "not reproduced: ours 0.4 [0.4, 0.4]"),
        ({"kind": "ratio", "value": 0.45, "tolerance": 0.2}, "consistent"),
        ({"kind": "lower"}, "reproduced"),
        ({"kind": "higher"}, "not reproduced: ours 0.4 [0.4, 0.4]"),
        ({"kind": "no_difference"}, "not reproduced: ours 0.4 [0.4, 0.4]"),
        ({"kind": "higher", "quantity": "ductility"}, "reproduced"),
    ],
)
def test_verdicts_follow_the_numbers(statistics, fields, verdict):
    (result,) = check_statement(statement(**fields), statistics)
    assert result.verdict == verdict


def test_value_verdict_is_consistent_only_inside_the_interval(statistics):
    half = T_2 * 1000.0 / math.sqrt(3)
    inside = Statement(text="t", kind="value", case="plain", value=4000.0 + 0.99 * half)
    outside = Statement(text="t", kind="value", case="plain", value=4000.0 + 1.01 * half)
    assert check_statement(inside, statistics)[0].holds
    (result,) = check_statement(outside, statistics)
    assert not result.holds and result.verdict.startswith("not reproduced: ours 4 kN [")


def test_statistics_against_time_by_hand(tmp_path):
    from beamparticle.campaigns.outputs import time_statistics_columns

    days = [86400.0, 604800.0]
    outcomes = []
    for seed, regions, radius in ((1, [0.0, 4.0], [np.nan, 2e-3]), (2, [1.0, 8.0], [1e-3, 4e-3])):
        outcome = fake_run(tmp_path / f"s{seed}", seed, 0.0, 0.0)
        write_csv(
            tmp_path / f"s{seed}" / "statistics_vs_time.csv",
            {"time_s": days, "n_regions": regions, "mean_equivalent_radius_m": radius},
        )
        outcomes.append(outcome)
    plain = [fake_run(tmp_path / "plain", 1, 1.0, 1e-4)]  # a case without: no rows
    statistics = aggregate([("skin", "m", outcomes), ("plain", "m", plain)], "skin")
    table = time_statistics_columns(statistics)
    assert set(table["case"]) == {"skin"}
    keys = zip(table["time_s"], table["statistic"], strict=True)
    rows = {key: k for k, key in enumerate(keys)}
    week = rows[(604800.0, "n_regions")]
    assert table["n"][week] == 2 and table["mean"][week] == 6.0
    half = 12.706205 * math.sqrt(8.0) / math.sqrt(2)  # t at 0.975, 1 dof; std sqrt(8)
    assert table["high"][week] == pytest.approx(6.0 + half, rel=1e-6)
    # a radius not yet defined on one seed (no closed cell): the other alone counts
    day = rows[(86400.0, "mean_equivalent_radius_m")]
    assert table["n"][day] == 1 and table["mean"][day] == 1e-3
    assert math.isnan(table["low"][day])
    assert time_statistics_columns(aggregate([("plain", "m", plain)], "plain")) is None
