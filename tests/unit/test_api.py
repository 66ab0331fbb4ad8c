"""The Python API: the same runs, validation and messages as the command line."""

import json

import numpy as np
import pytest

import beamparticle as bp
from beamparticle.errors import InputError
from tests.cli_helpers import EXAMPLES, beamparticle_in_process

BENDING = EXAMPLES / "three_point_bending.toml"


def test_a_quick_run_from_python_is_the_command_line_s(tmp_path):
    """The issue's check: bp.run(bp.load(...), quick=True) gives the command's peak."""
    run = bp.run(bp.load(BENDING), tmp_path / "api", quick=True, progress=False)
    command = beamparticle_in_process("run", BENDING, "--quick", "--out", tmp_path / "cli")
    assert command.returncode == 0, command.stderr
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert run.summary["results"]["peak_force_N"] == cli["results"]["peak_force_N"]
    assert run.results == run.summary["results"]
    assert f"peak_force_N = {cli['results']['peak_force_N']:.6g}" in command.stdout
    curve = run.table("force_displacement")
    assert curve["force_N"].max() == pytest.approx(run.results["peak_force_N"])
    assert "force_displacement" in run.tables and run.figures
    assert all(path.suffix == ".png" for path in run.plot())  # no notebook: the paths


def test_overrides_by_dotted_key_as_a_campaign_gives_them():
    base = bp.load(BENDING)
    changed = bp.load(BENDING, {"failure.critical_strain": 1.3e-4, "seed": 7})
    assert changed.failure.critical_strain == 1.3e-4 and changed.seed == 7
    same = bp.load(BENDING, failure__critical_strain=1.3e-4, seed=7)
    assert same == changed and base.failure.critical_strain != 1.3e-4
    from_dict = bp.load({"study": "lattice_elastic", "lattice": {"cell_size": 0.004}})
    assert from_dict.lattice.cell_size == 0.004


@pytest.mark.parametrize(
    ("source", "overrides", "needle"),
    [
        (BENDING, {"failure.critical_strain": -1.0}, "failure.critical_strain"),
        (BENDING, {"failure.no_such_key": 1.0}, "failure.no_such_key"),
        ({"study": "lattice_elastic", "lattice": {"cel_size": 1}}, None, "lattice.cel_size"),
        ({"study": "no_such_study"}, None, "study"),
        (EXAMPLES / "missing.toml", None, "missing.toml"),
    ],
)
def test_a_bad_key_raises_one_exception_naming_it(source, overrides, needle):
    with pytest.raises(InputError, match=needle.replace(".", r"\.")):
        bp.load(source, overrides)


def test_a_bad_run_option_is_named(tmp_path):
    config = bp.load(BENDING)
    with pytest.raises(InputError, match="seed"):
        bp.run(config, tmp_path / "a", seed=-1, progress=False)
    with pytest.raises(InputError, match="max_cells"):
        bp.run(config, tmp_path / "b", max_cells=0, progress=False)
    with pytest.raises(InputError, match="table"):
        bp.Run(path=tmp_path, summary={}).table("nothing")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_an_image_from_an_array_or_a_file(tmp_path):
    from skimage import io, util

    grey = np.full((160, 200), 0.8)
    grey[:, 19::30] = grey[19::30, :] = 0.2
    array_run = bp.analyze_image(
        grey, tmp_path / "array", pixel_size=1e-4, ks_samples=0, progress=False
    )
    # 5 x 4 cells: the line on the last column is the border, its cells are cut
    assert array_run.results["n_regions"] == 20 and array_run.outcome.regions.count == 20
    assert array_run.summary["pixel_size_given"] is True
    path = tmp_path / "grid.png"
    io.imsave(path, util.img_as_ubyte(grey), check_contrast=False)
    file_run = bp.analyze_image(path, tmp_path / "file", progress=False, ks_samples=0)
    assert file_run.summary["image"] == str(path.absolute())
    assert file_run.summary["pixel_size_given"] is False
    assert file_run.table("regions")["area_m2"].size == file_run.results["n_regions"] == 20
    with pytest.raises(InputError, match="options"):
        bp.analyze_image(grey, tmp_path / "both", options=_options(), ks_samples=0)
    with pytest.raises(InputError, match="pixel_size"):
        bp.analyze_image(grey, tmp_path / "bad", pixel_size=-1.0, progress=False)
    assert not (tmp_path / "bad").exists()


def _options():
    from beamparticle.imaging import AnalysisOptions

    return AnalysisOptions()


def test_a_campaign_s_options_are_checked_before_it_starts(tmp_path):
    with pytest.raises(InputError, match="--workers"):
        bp.campaign(
            EXAMPLES / "reference_study.toml",
            tmp_path / "c",
            workers=1,
            scheduler="tcp://127.0.0.1:1",
        )
    with pytest.raises(InputError, match="missing.toml"):
        bp.campaign(tmp_path / "missing.toml", tmp_path / "d", progress=False)
    assert not (tmp_path / "c").exists() and not (tmp_path / "d").exists()
