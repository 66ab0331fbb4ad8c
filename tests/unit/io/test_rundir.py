"""Run directories: the manifest of what a run wrote, and an overwrite that replaces only
that, never a file of the user's nor an input of the command."""

import json
import os

import pytest

from beamparticle.errors import InputError
from beamparticle.io.rundir import MARKER, RunDirectory, foreign_files, remove_run, run_files


def write_run(out, files=("summary.json", "tables/a.csv"), **options):
    """A run into `out` that writes `files` (their content names the run)."""
    with RunDirectory.create(out, **options) as run_dir:
        for name in files:
            run_dir.path(name).write_text(f"{name} of run {os.getpid()}\n")
    return out


def listing(directory):
    return sorted(str(p.relative_to(directory)) for p in directory.rglob("*"))


def test_the_manifest_lists_every_file_the_run_wrote(tmp_path):
    run = write_run(tmp_path / "run", files=("summary.json", "tables/a.csv", "figures/b.png"))
    marker = json.loads((run / MARKER).read_text())
    assert marker["files"] == ["figures/b.png", "summary.json", "tables/a.csv"]
    assert run_files(run) == {"figures/b.png", "summary.json", "tables/a.csv", MARKER}
    assert foreign_files(run, run_files(run)) == []


def test_overwrite_replaces_the_files_of_the_earlier_run(tmp_path):
    run = write_run(tmp_path / "run", files=("summary.json", "old/only.csv"))
    write_run(run, files=("summary.json", "new.csv"), overwrite=True)
    assert listing(run) == [MARKER, "new.csv", "summary.json"]
    assert not list(tmp_path.glob(".run*"))  # no staging or old directory left


@pytest.mark.parametrize(
    ("added", "named"),
    [
        (["my_notes.txt"], "my_notes.txt"),
        (["my_plots/plot.png"], "my_plots/"),
        (["tables/mine.csv"], "tables/mine.csv"),
        (["empty/"], "empty/"),
    ],
)
def test_a_file_of_the_user_s_stops_an_overwrite_and_nothing_is_removed(tmp_path, added, named):
    run = write_run(tmp_path / "run")
    for name in added:
        target = run / name
        if name.endswith("/"):
            target.mkdir()
        else:
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text("the user's")
    before = {p: p.read_bytes() for p in run.rglob("*") if p.is_file()}
    with pytest.raises(InputError, match=f"did not write \\({named}\\).*nothing was removed"):
        write_run(run, overwrite=True)
    assert {p: p.read_bytes() for p in run.rglob("*") if p.is_file()} == before
    assert not list(tmp_path.glob(".run*"))


def test_a_link_in_place_of_a_directory_of_the_run_is_foreign(tmp_path):
    """Replacing a run's folder by a link to the user's data: the files listed under it
    are the user's now (an overwrite would remove them through the link)."""
    run = write_run(tmp_path / "run")
    data = tmp_path / "data"
    data.mkdir()
    (data / "a.csv").write_text("the user's table")
    (run / "tables" / "a.csv").unlink()
    (run / "tables").rmdir()
    (run / "tables").symlink_to(data, target_is_directory=True)
    with pytest.raises(InputError, match=r"did not write \(tables\)"):
        write_run(run, overwrite=True)
    assert (data / "a.csv").read_text() == "the user's table"


def test_a_file_added_while_the_run_computes_is_kept(tmp_path):
    run = write_run(tmp_path / "run")
    refused = pytest.raises(InputError, match=r"did not write \(late.txt\)")
    with refused, RunDirectory.create(run, overwrite=True) as run_dir:
        run_dir.path("summary.json").write_text("new")
        (run / "late.txt").write_text("written during the run")
    assert (run / "late.txt").read_text() == "written during the run"
    assert (run / "summary.json").read_text().startswith("summary.json of run")
    assert not list(tmp_path.glob(".run*"))  # the new run's staging directory is gone


def test_a_directory_made_while_the_run_computes_is_not_replaced_without_overwrite(tmp_path):
    out = tmp_path / "run"
    with pytest.raises(InputError, match="not empty"), RunDirectory.create(out) as run_dir:
        run_dir.path("summary.json").write_text("new")
        out.mkdir()
        (out / "notes.txt").write_text("mine")
    assert listing(out) == ["notes.txt"]


def test_a_run_of_an_earlier_version_without_a_manifest_is_refused(tmp_path):
    run = write_run(tmp_path / "run")
    marker = json.loads((run / MARKER).read_text())
    del marker["files"]
    (run / MARKER).write_text(json.dumps(marker))
    with pytest.raises(InputError, match="earlier version .* remove the directory yourself"):
        write_run(run, overwrite=True)
    assert listing(run) == [MARKER, "summary.json", "tables", "tables/a.csv"]


def test_an_input_inside_the_target_is_never_replaced(tmp_path):
    run = write_run(tmp_path / "run", files=("summary.json", "photo.png"))
    with pytest.raises(InputError, match=r"holds an input of this command \(.*photo.png\)"):
        write_run(run, overwrite=True, inputs=[run / "photo.png"])
    with pytest.raises(InputError, match="holds an input"):
        write_run(run, overwrite=True, inputs=[run])  # compare-cracks A A --out A
    assert (run / "photo.png").exists()
    write_run(run, overwrite=True, inputs=[tmp_path / "elsewhere.png"])  # outside: fine


def test_remove_run_removes_the_listed_files_only(tmp_path):
    run = write_run(tmp_path / "run")
    remove_run(run)
    assert not run.exists()
    run = write_run(tmp_path / "run")
    (run / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="notes.txt"):
        remove_run(run)
    assert (run / "summary.json").exists()
