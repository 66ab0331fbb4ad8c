"""The command line: exit codes, messages, nothing written on bad input."""

import pytest

from tests.cli_helpers import beamparticle


def test_info_lists_versions_and_backends():
    result = beamparticle("info")
    assert result.returncode == 0, result.stderr
    assert "numpy" in result.stdout and "superlu" in result.stdout


def test_run_help_names_every_study():
    from beamparticle.study import REGISTRY

    result = beamparticle("run", "--help")
    assert result.returncode == 0, result.stderr
    text = " ".join(result.stdout.split())
    missing = [name for name in REGISTRY if name not in text]
    assert not missing, missing


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ('study = "lattice_elastic"\n[specimen]\nheight = -0.1\n', "specimen.height"),
        ('study = "lattice_elastic"\n[specimen]\nnotch_depth = 0.5\n', "specimen.notch_depth"),
        ('study = "lattice_elastic"\nbogus = 1\n', "bogus: unknown key"),
        (
            'study = "lattice_elastic"\n[material]\nyoung_modulus = -1e9\n',
            "material.young_modulus",
        ),
        ('study = "lattice_elastic"\n[lattice]\ncell_size = 1.0\n', "lattice.cell_size"),
        ('study = "nope"\n', "study: expected one of"),
        ("study = \n", "not valid TOML"),
    ],
)
def test_bad_study_file_exit_2_nothing_written(tmp_path, text, needle):
    study = tmp_path / "bad.toml"
    study.write_text(text)
    result = beamparticle("run", str(study), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert needle in result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]
