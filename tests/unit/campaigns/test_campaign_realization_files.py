"""``realization_files = "first"``: the first mesh of each case writes everything, the
others their tables only, and the tables and the campaign's results are the same bits."""

from beamparticle.campaigns.resolve import load_campaign
from beamparticle.campaigns.runner import run_campaign
from tests.campaign_helpers import SMALL_DRYING, lattice_campaign, outputs, write_campaign

CASES = f"""\
[cases.plain]
[cases.dried.shrinkage]
source = "drying"
[cases.dried.drying]
{SMALL_DRYING}"""
TABLES = {"events.csv", "force_displacement.csv", "summary.json"}
EVERYTHING = {
    "final.vtu",
    "peak.vtu",
    "crack_pattern.png",
    "crack_pattern_zoom.png",
    "force_displacement.png",
}


def run(tmp_path, name, files, client):
    text = lattice_campaign(3, CASES).replace(
        'base = "small_bending.toml"',
        f'base = "small_bending.toml"\nrealization_files = "{files}"',
    )
    path = write_campaign(tmp_path / name, text)
    outcome = run_campaign(load_campaign(path), tmp_path / name / "out", client=client)
    assert outcome.computed == 6 and not outcome.failures
    return tmp_path / name / "out"


def test_only_the_first_mesh_writes_snapshots_and_figures(tmp_path, thread_client):
    first = run(tmp_path, "first", "first", thread_client)
    every = run(tmp_path, "all", "all", thread_client)
    for case in ("plain", "dried"):
        runs = first / "cases" / case / "lattice"
        names = {p.name for p in (runs / "seed-1").iterdir()}
        assert names >= EVERYTHING
        for seed in (2, 3):
            names = {p.name for p in (runs / f"seed-{seed}").iterdir()}
            assert names >= TABLES and not names & EVERYTHING
            assert "drying" not in names  # the case's drying is in the first mesh's
        dried = {"drying"} if case == "dried" else set()
        names = {p.name for p in (every / "cases" / case / "lattice" / "seed-3").iterdir()}
        assert names >= EVERYTHING | dried
    assert (runs / "seed-1" / "drying" / "mass_loss.csv").exists()
    assert "drying_cracks.csv" in {p.name for p in (runs / "seed-2").iterdir()}
    # the same tables, results and figures of the campaign, bit for bit
    assert outputs(first) == outputs(every)
    assert sorted(p.name for p in (first / "patterns").iterdir()) == [
        "dried-lattice.png",
        "plain-lattice.png",
    ]
