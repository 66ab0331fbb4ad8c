"""examples/lattice_elastic.toml runs through the command line in quick mode."""

import json
import tomllib

import numpy as np
import pytest

from beamparticle.io import read_csv
from beamparticle.lattice.assembly import beam_response
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.homogenization import uniaxial_elastic_test
from beamparticle.studies.common import lattice_for_study, quick_cells
from beamparticle.study import parse_study, run_study
from tests.cli_helpers import EXAMPLES, beamparticle

STUDY = EXAMPLES / "lattice_elastic.toml"


def test_lattice_elastic_example(tmp_path):
    out = tmp_path / "run"
    result = beamparticle("run", STUDY, "--quick", "--out", out)
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    results = summary["results"]
    assert {"young_modulus", "poisson_ratio", "anisotropy"} <= set(results)
    assert abs(results["young_modulus"] / 34e9 - 1) < 0.05
    assert abs(results["poisson_ratio"] - 0.2) < 0.03
    # the config as run: quick mode doubles the 2 mm cells of the file
    assert summary["seed"] == 7 and summary["quick"] is True
    assert summary["config"]["lattice"]["cell_size"] == 0.004
    table = read_csv(out / "elastic_tests.csv")
    assert list(table["axis"]) == ["x", "y"]
    for name in ("mesh.png", "deformed_x.png", "tension_x.vtu", "tension_y.vtu"):
        assert (out / name).stat().st_size > 0


def test_seed_option_overrides_and_same_seed_same_result(tmp_path):
    runs = []
    for name, seed in (("a", 3), ("b", 3), ("c", 4)):
        out = tmp_path / name
        result = beamparticle("run", STUDY, "--quick", "--seed", seed, "--out", out)
        assert result.returncode == 0, result.stderr
        runs.append(json.loads((out / "summary.json").read_text()))
    assert runs[0]["seed"] == 3
    assert runs[0]["results"]["young_modulus"] == runs[1]["results"]["young_modulus"]
    assert runs[0]["results"]["young_modulus"] != runs[2]["results"]["young_modulus"]


def test_a_failure_section_checks_the_tests_against_its_criterion(tmp_path):
    """With ``[failure]`` the summary gives each test's largest failure index (that of
    the beams' strain and rotation in the test), and the constants stay the same."""
    text = STUDY.read_text()
    runs = {}
    for name, extra in (("plain", ""), ("checked", "\n[failure]\ncritical_strain = 2e-4\n")):
        config = parse_study(tomllib.loads(text + extra))
        runs[name] = run_study(config, tmp_path / name, quick=True).summary["results"]
        lattice = lattice_for_study(
            config.specimen.to_specimen(),
            quick_cells(config).lattice,
            config.material,
            rng=np.random.default_rng(config.seed),
        )[0]
    plain, checked = runs["plain"], runs["checked"]
    assert "max_failure_index_x" not in plain
    for key in ("young_modulus", "poisson_ratio", "anisotropy"):
        assert checked[key] == plain[key]
    criterion = FailureCriterion(2e-4, 2e-3)
    for axis in "xy":
        test = uniaxial_elastic_test(lattice, axis, strain=1e-4)
        response = beam_response(lattice, test.solution.displacement)
        expected = criterion.index(response.mechanical_strain, response.rotation).max()
        assert checked[f"max_failure_index_{axis}"] == pytest.approx(expected, rel=1e-9)
        assert 0.25 < checked[f"max_failure_index_{axis}"] < 1


def test_a_law_that_softens_is_refused_naming_the_key(tmp_path):
    study = tmp_path / "softening.toml"
    study.write_text(
        STUDY.read_text() + '\n[failure]\nlaw = "sawtooth"\nfracture_energy = 100.0\n'
    )
    result = beamparticle("run", study, "--quick", "--out", tmp_path / "out")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "failure.law: expected 'brittle'" in lines[0], result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "out").exists()
