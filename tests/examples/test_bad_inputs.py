"""Bad input through the command line: one line naming the key or file, exit 2, no
traceback, nothing created under ``--out`` (nor its parents)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.cli_helpers import EXAMPLES, beamparticle, beamparticle_in_process

BENDING = (EXAMPLES / "three_point_bending.toml").read_text()
ELASTIC = 'study = "lattice_elastic"\n'
DRYING = 'study = "drying"\n'
MAZARS = 'study = "mazars_bending"\n'


def with_section(text: str, section: str, lines: str) -> str:
    """`text` with `lines` added to its `[section]` (created if absent)."""
    header = f"[{section}]\n"
    if header in text:
        return text.replace(header, header + lines + "\n", 1)
    return text + f"\n{header}{lines}\n"


#: (case id, study file text, text expected in the one line of error)
STUDY_FILES = [
    ("unknown-top-key", ELASTIC + "bogus = 1\n", "bogus: unknown key"),
    ("unknown-section", ELASTIC + "[bogus]\na = 1\n", "bogus: unknown key"),
    ("unknown-key-in-section", ELASTIC + "[specimen]\nlenght = 1.0\n", "specimen.lenght"),
    ("missing-study", "[specimen]\nlength = 1.0\n", "study"),
    ("unknown-study", 'study = "nope"\n', "expected one of"),
    ("study-not-a-string", "study = 3\n", "study"),
    ("negative-height", ELASTIC + "[specimen]\nheight = -0.1\n", "specimen.height"),
    ("zero-length", ELASTIC + "[specimen]\nlength = 0.0\n", "specimen.length"),
    ("length-as-string", ELASTIC + '[specimen]\nlength = "0.84"\n', "specimen.length"),
    ("length-as-bool", ELASTIC + "[specimen]\nlength = true\n", "specimen.length"),
    ("seed-as-bool", ELASTIC + "seed = true\n", "seed"),
    ("seed-as-float", ELASTIC + "seed = 1.5\n", "seed"),
    ("negative-seed", ELASTIC + "seed = -1\n", "seed"),
    ("nan-modulus", ELASTIC + "[material]\nyoung_modulus = nan\n", "material.young_modulus"),
    ("inf-modulus", ELASTIC + "[material]\nyoung_modulus = inf\n", "material.young_modulus"),
    ("negative-modulus", ELASTIC + "[material]\nyoung_modulus = -1e9\n", "young_modulus"),
    ("poisson-half", ELASTIC + "[material]\npoisson_ratio = 0.5\n", "material.poisson_ratio"),
    ("negative-density", ELASTIC + "[material]\ndensity = -1.0\n", "material.density"),
    ("notch-too-deep", ELASTIC + "[specimen]\nnotch_depth = 0.5\n", "specimen.notch_depth"),
    (
        "notch-outside",
        ELASTIC + "[specimen]\nnotch_depth = 0.01\nnotch_position = 1.0\n",
        "specimen.notch_position",
    ),
    ("cells-too-large", ELASTIC + "[lattice]\ncell_size = 1.0\n", "lattice.cell_size"),
    ("cells-too-many", ELASTIC + "[lattice]\ncell_size = 1e-6\n", "lattice.cell_size"),
    (
        "cells-too-many-still",
        BENDING.replace("cell_size = 0.002", "cell_size = 1e-4"),
        "lattice.cell_size",
    ),
    ("huge-specimen", ELASTIC + "[specimen]\nlength = 1e308\n", "lattice.cell_size"),
    (
        "min-distance",
        ELASTIC + "[lattice]\nmin_distance_factor = 0.9\n",
        "lattice.min_distance_factor",
    ),
    (
        "half-beam-properties",
        ELASTIC + "[lattice]\nbeam_modulus = 1e10\n",
        "lattice.inertia_factor",
    ),
    (
        "missing-table",
        ELASTIC + '[lattice]\ncalibration_table = "nope.csv"\n',
        "lattice.calibration_table",
    ),
    (
        "critical-strain",
        BENDING.replace("critical_strain = 1.2e-4", "critical_strain = -1.0"),
        "failure.critical_strain",
    ),
    ("exponent", BENDING + "\n", None),  # placeholder replaced below
    (
        "sawtooth-without-energy",
        with_section(BENDING, "failure", 'law = "sawtooth"'),
        "failure.fracture_energy",
    ),
    (
        "one-tooth",
        with_section(BENDING, "failure", 'law = "sawtooth"\nfracture_energy = 100.0\nteeth = 1'),
        "failure.teeth",
    ),
    (
        "energy-of-brittle-beams",
        with_section(BENDING, "failure", "fracture_energy = 100.0"),
        "failure.law",
    ),
    (
        "friction",
        BENDING.replace("friction_coefficient = 0.3   # typical", "friction_coefficient = -0.3"),
        "contact.friction_coefficient",
    ),
    (
        "support-friction-negative",
        with_section(BENDING, "contact", "support_friction = -0.5"),
        "contact.support_friction",
    ),
    ("span-too-long", BENDING.replace("span = 0.80", "span = 2.0"), "bending.span"),
    (
        "plate-too-wide",
        BENDING.replace("plate_width = 0.01", "plate_width = 0.5"),
        "bending.plate_width",
    ),
    (
        "control-unnotched",
        with_section(BENDING, "loading", 'control = "crack_opening"'),
        "loading.control",
    ),
    ("control-unknown", with_section(BENDING, "loading", 'control = "force"'), "loading.control"),
    (
        "stop-fraction",
        with_section(BENDING, "loading", "stop_force_fraction = 1.5"),
        "loading.stop_force_fraction",
    ),
    ("max-events", with_section(BENDING, "loading", "max_events = 0"), "loading.max_events"),
    ("backend", with_section(BENDING, "solver", 'backend = "magic"'), "solver.backend"),
    (
        "shrinkage-source",
        with_section(BENDING, "shrinkage", 'source = "rain"'),
        "shrinkage.source",
    ),
    (
        "uniform-without-strain",
        with_section(BENDING, "shrinkage", 'source = "uniform"'),
        "shrinkage.strain",
    ),
    (
        "profile-without-depth",
        with_section(BENDING, "shrinkage", 'source = "profile"\nsurface_strain = -6e-4'),
        "shrinkage.penetration_depth",
    ),
    ("drying-without-source", with_section(BENDING, "drying", "duration = 1000.0"), "drying"),
    (
        "drying-time-beyond",
        with_section(
            with_section(BENDING, "shrinkage", 'source = "drying"\ntime = 2000.0'),
            "drying",
            "duration = 1000.0",
        ),
        "shrinkage.time",
    ),
    (
        "creep-negative",
        with_section(BENDING, "shrinkage", "creep_coefficient = -1.0"),
        "shrinkage.creep_coefficient",
    ),
    (
        "humidity-above-one",
        DRYING + "[drying]\nambient_relative_humidity = 1.5\n",
        "drying.ambient_relative_humidity",
    ),
    (
        "humidity-zero",
        DRYING + "[drying]\ninitial_relative_humidity = 0.0\n",
        "drying.initial_relative_humidity",
    ),
    (
        "humidity-one",
        DRYING + "[drying]\ninitial_relative_humidity = 1.0\n",
        "drying.initial_relative_humidity",
    ),
    (
        "wetting",
        DRYING + "[drying]\ninitial_relative_humidity = 0.2\nambient_relative_humidity = 0.3\n",
        "drying.ambient_relative_humidity",
    ),
    ("drying-face", DRYING + '[drying]\ndrying_faces = ["front"]\n', "drying.drying_faces"),
    (
        "drying-face-twice",
        DRYING + '[drying]\ndrying_faces = ["top", "top"]\n',
        "drying.drying_faces",
    ),
    (
        "exchange-face",
        DRYING + "[drying]\nexchange_coefficients = { left = 1e-6 }\n",
        "drying.exchange_coefficients",
    ),
    (
        "output-times",
        DRYING + "[drying]\nduration = 100.0\noutput_times = [200.0]\n",
        "drying.output_times",
    ),
    (
        "drying-elements",
        DRYING + "[drying]\nelement_size = 1e-7\nsurface_element_size = 1e-8\n",
        "drying.element_size",
    ),
    ("preset", DRYING + '[drying]\npreset = "XX"\n', "drying.preset"),
    (
        "mazars-threshold",
        MAZARS + "[mazars]\ndamage_threshold = -1.0\n",
        "mazars.damage_threshold",
    ),
    ("mazars-key", MAZARS + "[mazars]\ntension_bb = 1.0\n", "mazars.tension_bb"),
    ("mazars-elements", MAZARS + "[mesh]\nelement_size = 1e-6\n", "mesh.element_size"),
    ("mazars-control", MAZARS + '[loading]\ncontrol = "deflection"\n', "loading.control"),
    ("toml-syntax", "study = \n", "not valid TOML"),
    ("toml-duplicate", ELASTIC + "seed = 1\nseed = 2\n", "not valid TOML"),
    ("not-utf8", None, "not UTF-8"),  # written as bytes below
    ("binary", None, "not UTF-8"),
]
# a real exponent case instead of the placeholder
STUDY_FILES[STUDY_FILES.index(next(c for c in STUDY_FILES if c[0] == "exponent"))] = (
    "exponent",
    with_section(BENDING, "failure", "strain_exponent = 0.5"),
    "failure.strain_exponent",
)
BYTES = {
    "not-utf8": b'study = "lattice_elastic"\n# r\xe9sistance\n',
    "binary": bytes(range(256)),
}


def assert_clean_failure(result, needle, out: Path, code: int = 2, *, progress_lines=False):
    """One line of error (after the progress lines of a batch run, if the error could
    only be found while running), no traceback, nothing under --out or its parents."""
    assert result.returncode == code, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    if progress_lines:
        assert all(": started" in line or ": done in" in line for line in lines[:-1])
        lines = lines[-1:]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    if needle:
        assert needle in lines[0]
    assert not out.exists() and not out.parent.exists()


@pytest.mark.parametrize(("case", "text", "needle"), STUDY_FILES, ids=[c[0] for c in STUDY_FILES])
def test_bad_study_files(tmp_path, case, text, needle):
    study = tmp_path / "bad.toml"
    if case in BYTES:
        study.write_bytes(BYTES[case])
    else:
        study.write_text(text)
    out = tmp_path / "deep" / "out"  # its parent does not exist either
    result = beamparticle_in_process("run", study, "--out", out)
    assert_clean_failure(result, needle, out)
    assert str(study) in result.stderr  # the file is named
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


#: (case id, arguments after `run STUDY`, text expected)
OPTIONS = [
    ("seed-float", ["--seed", "1.5"], "--seed"),
    ("seed-negative", ["--seed", "-3"], "--seed"),
    ("seed-word", ["--seed", "one"], "--seed"),
    ("unknown-option", ["--bogus"], "--bogus"),
    ("max-cells", ["--max-cells", "0"], "--max-cells"),
    ("max-cells-float", ["--max-cells", "1e5"], "--max-cells"),
]


@pytest.mark.parametrize(("case", "arguments", "needle"), OPTIONS, ids=[c[0] for c in OPTIONS])
def test_bad_options(tmp_path, case, arguments, needle):
    out = tmp_path / "deep" / "out"
    result = beamparticle_in_process(
        "run", EXAMPLES / "lattice_elastic.toml", "--out", out, *arguments
    )
    assert_clean_failure(result, needle, out)


def test_missing_study_file_and_a_directory(tmp_path):
    out = tmp_path / "deep" / "out"
    for path in (tmp_path / "nope.toml", tmp_path):
        result = beamparticle("run", path, "--out", out)
        assert_clean_failure(result, str(path), out)


def test_a_problem_beyond_the_limits_can_be_allowed_deliberately(tmp_path):
    study = tmp_path / "s.toml"
    study.write_text(ELASTIC + "[lattice]\ncell_size = 0.0005\n")  # 40,000 cells
    out = tmp_path / "a" / "run"
    result = beamparticle("run", study, "--out", out, "--max-cells", "1000")
    assert_clean_failure(result, "more than the limit of 1e+03", out)
    assert "--max-cells" in result.stderr


SMALL_SKIN = 'study = "surface_cracking"\n[surface]\nwidth = 0.02\nheight = 0.02\n'
TENSION = (EXAMPLES / "uniaxial_tension.toml").read_text()


@pytest.mark.parametrize(
    "text", [BENDING, TENSION, SMALL_SKIN], ids=["bending", "tension", "surface"]
)
def test_a_fracture_energy_below_the_beams_elastic_energy_is_refused(tmp_path, text):
    # known once the lattice is built: the longest beam stores more at its threshold
    # (every study builds its law the same way: the surface study once ignored it)
    study = tmp_path / "tough.toml"
    study.write_text(with_section(text, "failure", 'law = "sawtooth"\nfracture_energy = 1e-6'))
    out = tmp_path / "a" / "run"
    result = beamparticle("run", study, "--quick", "--out", out)
    assert_clean_failure(result, "failure.fracture_energy: a beam", out, progress_lines=True)
    assert str(study) in result.stderr


def test_errors_found_during_a_run_name_the_file_and_create_nothing(tmp_path):
    # a plate over fewer than two cells is only known once the lattice is built
    study = tmp_path / "plates.toml"
    study.write_text(BENDING.replace("plate_width = 0.01", "plate_width = 0.0015"))
    out = tmp_path / "a" / "b" / "run"
    result = beamparticle("run", study, "--quick", "--out", out)
    assert_clean_failure(result, "bending.plate_width", out, progress_lines=True)
    assert str(study) in result.stderr
    assert not (tmp_path / "a").exists()


def test_a_relative_calibration_table_is_read_beside_the_study_file(tmp_path):
    table = Path(__file__).resolve().parents[2] / "src/beamparticle/lattice/calibration_table.csv"
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "table.csv").write_bytes(table.read_bytes())
    study = folder / "s.toml"
    study.write_text(ELASTIC + '[lattice]\ncalibration_table = "table.csv"\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    result = beamparticle("run", study, "--quick", "--out", tmp_path / "run", cwd=elsewhere)
    assert result.returncode == 0, result.stderr


def test_wetting_is_run_when_asked(tmp_path):
    study = tmp_path / "wet.toml"
    study.write_text(
        DRYING + "[drying]\ninitial_relative_humidity = 0.5\nambient_relative_humidity = 0.9\n"
        "allow_wetting = true\nduration = 86400.0\n"
    )
    result = beamparticle("run", study, "--quick", "--out", tmp_path / "run")
    assert result.returncode == 0, result.stderr


# ----------------------------------------------------------------- run directories
def test_overwrite_replaces_an_earlier_run_only(tmp_path):
    study = EXAMPLES / "mazars_uniaxial.toml"
    run = tmp_path / "run"
    assert beamparticle("run", study, "--quick", "--out", run).returncode == 0
    assert beamparticle("run", study, "--quick", "--out", run, "--overwrite").returncode == 0
    # a directory holding anything else is never replaced
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("keep")
    result = beamparticle("run", study, "--quick", "--out", other, "--overwrite")
    assert result.returncode == 2 and "is not a beamparticle run" in result.stderr
    assert (other / "keep.txt").read_text() == "keep"


@pytest.mark.parametrize("where", [".", ".."])
def test_overwrite_never_replaces_the_current_directory_or_a_parent(tmp_path, where):
    here = tmp_path / "work" / "here"
    here.mkdir(parents=True)
    (here / "keep.txt").write_text("keep")
    study = EXAMPLES / "mazars_uniaxial.toml"
    result = beamparticle("run", study, "--quick", "--out", where, "--overwrite", cwd=here)
    assert result.returncode == 2
    assert "current directory or one of its parents" in result.stderr
    assert (here / "keep.txt").read_text() == "keep"


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP", "SIGINT"])
def test_a_signal_leaves_nothing_behind(tmp_path, name):
    number = getattr(signal, name)
    out = tmp_path / "t" / "run"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "beamparticle.cli",
            "run",
            str(EXAMPLES / "demo.toml"),
            "--out",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # wait until the run has started writing (its staging directory exists)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list((tmp_path / "t").glob(".run.*.partial")):
        time.sleep(0.05)
    time.sleep(0.5)
    process.send_signal(number)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 128 + number, stderr
    assert "interrupted: nothing written" in stderr and "Traceback" not in stderr
    assert not out.exists()
    assert not any((tmp_path / "t").iterdir()) if (tmp_path / "t").exists() else True


def test_the_staging_directory_of_a_dead_run_is_removed(tmp_path):
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    pid = int(dead.stdout)
    stale = tmp_path / f".run.{pid}.abcd.partial"
    stale.mkdir()
    (stale / "half.csv").write_text("x")
    alive = tmp_path / f".run.{os.getpid()}.efgh.partial"  # ours: a live process
    alive.mkdir()
    study = EXAMPLES / "mazars_uniaxial.toml"
    assert beamparticle("run", study, "--quick", "--out", tmp_path / "run").returncode == 0
    assert not stale.exists() and alive.exists()


# ----------------------------------------------------------------- calibrate
def test_calibrate_checks_its_output_before_computing(tmp_path):
    started = time.perf_counter()
    result = beamparticle("calibrate", "--meshes", "2", "--out", "/proc/nope/t.csv")
    assert result.returncode == 2 and "/proc/nope/t.csv" in result.stderr
    assert time.perf_counter() - started < 20  # nothing was computed
    existing = tmp_path / "notes.csv"
    existing.write_text("my,own\n1,2\n")
    result = beamparticle("calibrate", "--out", existing, "--overwrite")
    assert result.returncode == 2 and "never replaces" in result.stderr
    assert existing.read_text() == "my,own\n1,2\n"


def test_calibrate_refuses_a_too_fine_mesh(tmp_path):
    result = beamparticle("calibrate", "--cell-size", "1e-7", "--out", tmp_path / "t.csv")
    assert result.returncode == 2 and "--cell-size" in result.stderr


# ----------------------------------------------------------------- help and feedback
def test_run_help_says_what_the_options_do():
    result = beamparticle("run", "--help", env={"COLUMNS": "80"})
    assert result.returncode == 0
    text = result.stdout
    for needle in (
        "three_point_bending",
        "mazars_bending",
        "runs/FILE-DATE-TIME",
        "coarser cells",
        "earlier run",
    ):
        # typer versions wrap the help at different places (one wraps after "DATE-")
        assert "".join(needle.split()) in "".join(text.split())
    assert "<bool>" not in text
    assert max(len(line) for line in text.splitlines()) <= 80


def test_version():
    result = beamparticle("--version")
    assert result.returncode == 0 and result.stdout.startswith("beamparticle ")


def test_batch_jobs_get_a_line_per_stage(tmp_path):
    # standard error is a pipe here, not a terminal: no bar, a line per stage
    result = beamparticle(
        "run", EXAMPLES / "notched_bending.toml", "--quick", "--out", tmp_path / "run"
    )
    assert result.returncode == 0, result.stderr
    for stage in ("lattice", "notch", "resting", "bending"):
        assert f"{stage}: started" in result.stderr
        assert f"{stage}: done in" in result.stderr


def test_coupled_studies_write_the_drying_figures_and_series(tmp_path):
    result = beamparticle(
        "run", EXAMPLES / "drying_bending_fe.toml", "--quick", "--out", tmp_path / "run"
    )
    assert result.returncode == 0, result.stderr
    drying = tmp_path / "run" / "drying"
    for name in ("mass_loss.csv", "drying.pvd", "humidity_maps.png", "mass_loss.png"):
        assert (drying / name).exists(), name


def test_a_bending_run_that_never_reaches_its_test_fails_and_writes_nothing(tmp_path):
    # a shrinkage that cuts the small beam to pieces: the run stops before its test, which
    # is a failed experiment (exit 1, the stop named), not a 0 N result
    text = (
        BENDING.replace("length = 0.84", "length = 0.24")
        .replace("height = 0.10", "height = 0.06")
        .replace("span = 0.80", "span = 0.20")
    )
    text = with_section(
        text,
        "shrinkage",
        'source = "profile"\nsurface_strain = -0.04\npenetration_depth = 0.01',
    )
    study = tmp_path / "crumbles.toml"
    study.write_text(text)
    out = tmp_path / "a" / "run"
    result = beamparticle("run", study, "--quick", "--out", out)
    assert_clean_failure(
        result,
        "the bending test never started: mechanism: in stage shrinkage",
        out,
        code=1,
        progress_lines=True,
    )
