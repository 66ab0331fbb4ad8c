"""examples/surface_cracking.toml runs through the command line in quick mode; a skin that
shrinks enough cracks into closed cells, measured like a photograph; bad inputs end in
one line."""

import csv
import json
import tomllib

import numpy as np
import pytest

from beamparticle.drying import simulate_drying
from beamparticle.io.tables import read_csv
from beamparticle.study import parse_study, run_study
from tests.cli_helpers import EXAMPLES, beamparticle, beamparticle_in_process

EXAMPLE = EXAMPLES / "surface_cracking.toml"

#: the keys of analyze-image's results, also in a surface cracking run's summary
ANALYSIS_KEYS = (
    "n_regions",
    "mean_equivalent_radius_m",
    "weibull_shape",
    "weibull_shape_interval",
    "weibull_scale_m",
    "weibull_scale_interval_m",
    "weibull_confidence",
    "ks_statistic",
    "ks_pvalue",
    "crack_length_density_m_per_m2",
)


def test_surface_cracking_example_quick(tmp_path):
    out = tmp_path / "run"
    result = beamparticle("run", str(EXAMPLE), "--quick", "--out", str(out))
    assert result.returncode == 0, result.stderr
    for name in (
        "summary.json",
        "regions.csv",
        "distribution.csv",
        "crack_pattern.png",
        "rendered_cracks.png",
        "crack_openings.csv",
        "statistics_vs_time.csv",
        "statistics_vs_time.png",
        "skin_shrinkage.csv",
        "events.csv",
        "breaks.csv",
        "image_analysis/summary.json",
        "patterns/t_0365_00d.vtu",
        "patterns/t_0365_00d.png",
        "drying/mass_loss.csv",
    ):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["study"] == "surface_cracking" and summary["quick"] is True
    results = summary["results"]
    assert set(ANALYSIS_KEYS) <= set(results)
    assert results["energy_balance_error"] < 1e-9
    # the skin shrinks relative to its substrate: a contraction, largest before the end
    assert results["largest_relative_strain"] < 0
    with (out / "statistics_vs_time.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [float(r["time_s"]) for r in rows] == [86400.0 * d for d in (1, 7, 28, 90, 365)]
    broken = [float(r["n_broken_beams"]) for r in rows]
    assert broken == sorted(broken)  # cracks stay


@pytest.mark.heavy
def test_a_skin_that_shrinks_enough_cracks_into_cells_measured_like_a_photograph(tmp_path):
    """A stronger shrinkage (k_sh four times the default) on a free-edged bonded skin:
    a network of closed cells, whose statistics are those of analyze-image run on the
    rendered picture."""
    study = tmp_path / "strong.toml"
    study.write_text(
        'study = "surface_cracking"\n'
        "[surface]\nwidth = 0.06\nheight = 0.06\nskin_depth = 0.005\n"
        "[lattice]\ncell_size = 0.001\n"
        "[drying]\nshrinkage_coefficient = 4e-3\nduration = 2419200.0\n"
        "[output]\nanalyze = 'final'\nks_samples = 0\n"
    )
    out = tmp_path / "run"
    result = beamparticle_in_process("run", str(study), "--out", str(out))
    assert result.returncode == 0, result.stderr
    results = json.loads((out / "summary.json").read_text())["results"]
    assert results["n_regions"] >= 5
    assert results["weibull_shape"] > 0 and len(results["weibull_shape_interval"]) == 2
    # the same pipeline on the written picture gives the same regions
    image = out / "rendered_cracks.png"
    again = beamparticle_in_process(
        "analyze-image", str(image), "--pixel-size", "50e-6", "--ks-samples", "0",
        "--no-figures", "--out", str(tmp_path / "analysis"),
    )  # fmt: skip
    assert again.returncode == 0, again.stderr
    photo = json.loads((tmp_path / "analysis" / "summary.json").read_text())["results"]
    assert photo["n_regions"] == results["n_regions"]
    assert photo["mean_equivalent_radius_m"] == pytest.approx(
        results["mean_equivalent_radius_m"], rel=1e-6
    )
    # no break before the relative strain reaches 0.9 times the far-field onset
    with (out / "skin_shrinkage.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    times = np.array([float(r["time_s"]) for r in rows])
    strain = np.array([float(r["relative_strain"]) for r in rows])
    near_onset = times[np.argmax(strain <= 0.9 * results["far_field_onset_strain"])]
    assert results["first_break_time_s"] >= near_onset


SMALL_SKIN = (
    'study = "surface_cracking"\n'
    "[surface]\nwidth = 0.02\nheight = 0.02\n"
    "[drying]\nshrinkage_coefficient = 4e-3\nduration = 604800.0\n"
    "[output]\ntimes = [604800.0]\nanalyze = 'final'\nks_samples = 0\n"
)


def test_a_sawtooth_skin_softens_its_beams_before_it_cracks(tmp_path):
    """With ``law = "sawtooth"`` the skin's beams lose their stiffness tooth by tooth and
    dissipate energy doing so: fewer of them are removed than brittle beams (the study
    once ran brittle beams whatever the law)."""
    dryings = []

    def drying_once(section, config, *, progress=None):  # both runs dry the same section
        if not dryings:
            dryings.append(simulate_drying(section, config, progress=progress))
        return dryings[0]

    runs = {}
    for law, lines in (("brittle", ""), ("sawtooth", 'law = "sawtooth"\nfracture_energy = 2.0\n')):
        config = parse_study(tomllib.loads(SMALL_SKIN + "[failure]\n" + lines))
        run_study(config, tmp_path / law, drying_solver=drying_once)
        results = json.loads((tmp_path / law / "summary.json").read_text())["results"]
        runs[law] = (results, read_csv(tmp_path / law / "events.csv"))
    (brittle, brittle_events), (sawtooth, events) = runs["brittle"], runs["sawtooth"]
    assert "n_soften_events" not in brittle and not np.any(brittle_events["kind"] == "soften")
    teeth = np.count_nonzero(events["kind"] == "soften")
    assert sawtooth["n_soften_events"] == teeth > 100
    assert sawtooth["dissipated_energy_softening_J"] > 0
    assert sawtooth["dissipated_energy_in_beams_J"] > 0
    # the tougher skin loses fewer beams, and breaks.csv lists its removals
    assert 0 < sawtooth["n_broken_beams"] < brittle["n_broken_beams"]
    breaks = read_csv(tmp_path / "sawtooth" / "breaks.csv")
    assert len(breaks["beam"]) == np.count_nonzero(events["kind"] == "break")
    assert sawtooth["energy_balance_error"] < 1e-9


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[surface]\ndrying_edges = ['front']\n", "surface.drying_edges"),
        ("[surface]\ndrying_edges = ['left', 'left']\n", "surface.drying_edges"),
        ("[surface]\nheld_edges = ['front']\n", "surface.held_edges"),
        ("[surface]\nheld_edges = ['left', 'left']\n", "surface.held_edges"),
        ("[surface]\nskin_depth = 0.2\n", "surface.skin_depth"),
        ("[surface]\nrestraint = 'glued'\n", "surface.restraint"),
        ("[surface]\nwidht = 0.1\n", "surface.widht"),
        ("[drying]\ndrying_faces = ['top', 'bottom']\n", "drying.drying_faces"),
        ("[drying]\nduration = 86400.0\n[output]\ntimes = [172800.0]\n", "output.times"),
        ("[lattice]\ncell_size = 0.05\n", "lattice.cell_size"),
        ("[output]\npixel_size = 1.0\n", "output.pixel_size"),
    ],
)
def test_bad_surface_inputs_exit_2_with_one_line_naming_the_key(tmp_path, text, key):
    study = tmp_path / "bad.toml"
    study.write_text('study = "surface_cracking"\n' + text)
    result = beamparticle_in_process("run", str(study), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert key in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.heavy
def test_restraints_as_cases_of_a_campaign_average_the_crack_statistics(tmp_path):
    """Each restraint a case, the statistics the Monte Carlo means of its realizations."""
    (tmp_path / "skin.toml").write_text(
        'study = "surface_cracking"\n'
        "[surface]\nwidth = 0.03\nheight = 0.03\n"
        "[drying]\nshrinkage_coefficient = 4e-3\nduration = 604800.0\n"
        "[output]\nanalyze = 'final'\nks_samples = 0\n"
    )
    campaign = tmp_path / "campaign.toml"
    campaign.write_text(
        "realizations = 2\nseed0 = 1\n[models.lattice]\nbase = 'skin.toml'\n"
        "[cases.bonded]\n[cases.wall.surface]\nrestraint = 'free'\nheld_edges = ['bottom']\n"
    )
    out = tmp_path / "out"
    result = beamparticle_in_process("campaign", campaign, "--workers", "1", "--out", out)
    assert result.returncode == 0, result.stderr
    cases = json.loads((out / "summary.json").read_text())["cases"]
    key = "drying_cracks_surface_length_per_area_m_per_m2"
    for case in cases:
        runs = sorted((out / "cases" / case["case"] / "lattice").glob("seed-*/summary.json"))
        values = [json.loads(run.read_text())["results"][key] for run in runs]
        assert len(values) == 2
        assert case["drying_cracks"][key] == pytest.approx(np.mean(values))
    bonded, wall = (next(c for c in cases if c["case"] == name) for name in ("bonded", "wall"))
    assert bonded["drying_cracks"][key] > wall["drying_cracks"][key] > 0
    # the statistics against time: at each output time the mean of the realizations'
    table = read_csv(out / "statistics_vs_time.csv")
    assert (out / "statistics_vs_time.png").exists()
    for case in ("bonded", "wall"):
        runs = sorted((out / "cases" / case / "lattice").glob("seed-*/statistics_vs_time.csv"))
        tables = [read_csv(run) for run in runs]
        rows = (table["case"] == case) & (table["statistic"] == "crack_length_per_area_m_per_m2")
        np.testing.assert_array_equal(table["time_s"][rows], tables[0]["time_s"])
        expected = np.mean([t["crack_length_per_area_m_per_m2"] for t in tables], axis=0)
        np.testing.assert_allclose(table["mean"][rows], expected, rtol=1e-12)
        assert np.all(table["n"][rows] == 2)
    # the four realizations dry the same skin: one FE drying, computed by the first and
    # read by the others, and a realization that read it is the run alone, bit for bit
    assert len(list((out / "shared").glob("drying-*.npz"))) == 1
    wall = out / "cases" / "wall" / "lattice" / "seed-2"
    config = json.loads((wall / "summary.json").read_text())["config"]
    alone = tmp_path / "alone"
    run_study(parse_study(config, source="seed-2"), alone)
    for table in ("skin_shrinkage.csv", "events.csv", "breaks.csv", "statistics_vs_time.csv"):
        assert (alone / table).read_bytes() == (wall / table).read_bytes(), table
