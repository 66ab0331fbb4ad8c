"""Bad campaign files and options: one line naming the key, exit code 2, nothing written.

Every bad file is checked through :func:`load_campaign` (what the command calls first);
a few of them, the options and a changed file on resume through the command itself.
"""

import json

import pytest

from beamparticle import __version__
from beamparticle.campaigns import cluster
from beamparticle.campaigns.resolve import load_campaign
from beamparticle.campaigns.resume import prepare_output
from beamparticle.errors import InputError
from beamparticle.info import source_digest
from tests.campaign_helpers import TWO_CASES, write_campaign
from tests.cli_helpers import beamparticle, beamparticle_in_process

GOOD = TWO_CASES.format(realizations=2)
TWO_MODELS = """\
realizations = 2
[models.lattice]
base = "small_bending.toml"
[models.fe]
realizations = 1
[models.fe.base]
study = "mazars_bending"
specimen = {length = 0.24, height = 0.06}
bending = {span = 0.2}
"""
CALIBRATION = """
[calibration]
case = "{case}"
[calibration.targets]
{target} = 4000.0
[calibration.models.lattice]
{target} = {{ key = "{key}", scaled_with = ["failure.critical_rotation"] }}
"""


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (GOOD.replace("realizations = 2", "realizations = 0"), "realizations: Input should be"),
        (GOOD.replace("realizations = 2", "realisations = 2"), "realisations: unknown key"),
        (
            GOOD + "[cases.bad.specimem]\nnotch_depth = 0.01\n",
            "cases.bad (model lattice): specimem",
        ),
        (GOOD.replace("notch_depth", "notch_dpth"), "specimen.notch_dpth: unknown key"),
        (
            GOOD + "[cases.bad.specimen]\nnotch_depth = 0.5\n",
            "specimen.notch_depth: expected a depth",
        ),
        (GOOD + "[cases.bad]\nseed = 3\n", "cases.bad.seed: set by the campaign"),
        (
            GOOD + "[cases.bad.specimen.length]\nx = 1\n",
            "cases.bad.specimen.length: expected a value",
        ),
        (
            GOOD + "[cases.bad.models.fe.specimen]\nnotch_depth = 0.01\n",
            "cases.bad.models.fe: expected one of lattice",
        ),
        (GOOD + 'reference_case = "nope"\n', ""),  # a key after a table: TOML puts it in the case
        (
            GOOD.replace("seed0 = 1", 'seed0 = 1\nreference_case = "nope"'),
            "reference_case: expected one of plain, notched",
        ),
        (
            GOOD
            + CALIBRATION.format(case="nope", target="peak_force", key="failure.critical_strain"),
            "calibration.case: expected one of plain, notched, got 'nope'",
        ),
        (
            GOOD + CALIBRATION.format(case="plain", target="peak", key="failure.critical_strain"),
            "calibration.targets.peak: expected one of peak_force",
        ),
        (
            GOOD
            + CALIBRATION.format(case="plain", target="peak_force", key="failure.critical_strian"),
            "calibration.models.lattice.peak_force: expected a positive number",
        ),
        (
            GOOD
            + CALIBRATION.format(case="plain", target="peak_force", key="failure.critical_strain")
            + 'displacement_at_peak = { key = "material.young_modulus" }\n',
            "calibration.models.lattice: expected an adjusted key for one or more of the "
            "targets (peak_force)",
        ),
        (
            GOOD
            + CALIBRATION.format(case="plain", target="peak_force", key="failure.critical_strain")
            + "[cases.notched.failure]\ncritical_strain = 1e-4\n",
            "cases.notched.failure.critical_strain: adjusted by the calibration",
        ),
        (
            GOOD.replace("small_bending.toml", "missing.toml"),
            "missing.toml: cannot read study file",
        ),
        (
            TWO_MODELS + "[cases.plain.lattice]\ncell_size = 0.004\n",
            "cases.plain (model fe): lattice: unknown key",
        ),
        (
            GOOD + "[[report.statements]]\ntext = 'x'\nkind = 'lower'\ncase = 'plain'\n",
            "report.statements.0.against: expected the case",
        ),
        (
            TWO_MODELS.replace("realizations = 1", 'realizations = 1\nrealization_files = "first"')
            + "[cases.plain]\n",
            "models.fe.realization_files: expected 'all' (the mazars_bending study has no "
            "output.files",
        ),
        (
            GOOD.replace(
                'base = "small_bending.toml"',
                'base = "small_bending.toml"\nrealization_files = "some"',
            ),
            "models.lattice.realization_files: Input should be 'all' or 'first'",
        ),
    ],
)
def test_bad_campaign_names_the_key_in_one_line(tmp_path, text, needle):
    path = write_campaign(tmp_path, text)
    with pytest.raises(InputError) as error:
        load_campaign(path)
    message = str(error.value)
    assert (needle or "reference_case") in message
    assert "\n" not in message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["campaign.toml", "small_bending.toml"]


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (GOOD.replace("realizations = 2", "realizations = 0"), "realizations: Input should be"),
        (
            GOOD
            + CALIBRATION.format(case="nope", target="peak_force", key="failure.critical_strain"),
            "calibration.case: expected one of plain, notched, got 'nope'",
        ),
    ],
)
def test_bad_campaign_exit_2_one_line_nothing_written(tmp_path, text, needle):
    path = write_campaign(tmp_path, text)
    result = beamparticle("campaign", path, "--out", tmp_path / "out", "--workers", "1")
    assert result.returncode == 2, result.stderr
    assert needle in result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        (["--workers", "0"], "--workers: expected 1 to"),
        (["--workers", "10000"], "--workers: expected 1 to"),
        (["--workers", "1", "--scheduler", "tcp://127.0.0.1:1"], "--workers: not with"),
        (["--scheduler", "localhost"], "--scheduler: expected an address"),
    ],
)
def test_bad_options(tmp_path, options, needle):
    path = write_campaign(tmp_path, GOOD)
    result = beamparticle("campaign", path, "--out", tmp_path / "out", *options)
    assert result.returncode == 2 and needle in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_unreachable_scheduler_names_the_option(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 1)
    unreachable = cluster.campaign_client(scheduler="tcp://127.0.0.1:9")
    with (
        pytest.raises(InputError, match="--scheduler: tcp://127.0.0.1:9: nothing listens"),
        unreachable,
    ):
        pass


def test_changed_campaign_is_refused_on_resume(tmp_path):
    path = write_campaign(tmp_path, GOOD)
    out = tmp_path / "out"
    prepare_output(load_campaign(path), out, resume=False)
    before = sorted(p.name for p in out.iterdir())
    path.write_text(GOOD.replace("notch_depth = 0.02", "notch_depth = 0.03"))
    result = beamparticle("campaign", path, "--out", out, "--resume", "--workers", "1")
    assert result.returncode == 2
    assert "configs.notched.lattice.specimen.notch_depth: 0.02 -> 0.03" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in out.iterdir()) == before
    # --quick is a change too; without --resume an existing campaign is left alone
    path.write_text(GOOD)
    quick = beamparticle("campaign", path, "--out", out, "--resume", "--quick")
    assert quick.returncode == 2 and "quick: False -> True" in quick.stderr
    fresh = beamparticle("campaign", path, "--out", out)
    assert fresh.returncode == 2 and "pass --resume" in fresh.stderr


def test_a_campaign_started_by_other_code_is_refused_on_resume(tmp_path):
    """Realizations and shared stages computed by another version of the code do not
    belong to the campaign: a resume names the source digest that changed."""
    path = write_campaign(tmp_path, GOOD)
    out = tmp_path / "out"
    prepare_output(load_campaign(path), out, resume=False)
    stored = json.loads((out / "campaign.json").read_text())
    assert stored["code"] == {"beamparticle": __version__, "source": source_digest()}
    stored["code"]["source"] = "0123456789abcdef"  # as another install wrote it
    (out / "campaign.json").write_text(json.dumps(stored))
    result = beamparticle("campaign", path, "--out", out, "--resume", "--workers", "1")
    assert result.returncode == 2
    assert f"code.source: '0123456789abcdef' -> '{source_digest()}'" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_an_out_that_cannot_be_written_is_refused_before_the_cluster(tmp_path, monkeypatch):
    """An existing empty directory without write permission (root writes anyway, so the
    refusal of the file system is simulated): one line naming it, nothing written."""
    from pathlib import Path

    path = write_campaign(tmp_path, GOOD)
    out = tmp_path / "out"
    out.mkdir()
    write_text = Path.write_text

    def refused(self, *args, **kwargs):
        if self.parent == out:
            raise PermissionError(13, "Permission denied", str(self))
        return write_text(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", refused)
    result = beamparticle_in_process("campaign", path, "--out", out, "--workers", "1")
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip() == f"error: {out}: cannot write there: Permission denied"
    assert not any(out.iterdir())
