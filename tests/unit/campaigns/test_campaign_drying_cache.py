"""The FE drying of a case is computed once, stored losslessly, and read by every seed."""

import numpy as np

from beamparticle.campaigns import drying_cache
from beamparticle.campaigns.drying_cache import DryingInput, load_drying, save_drying
from beamparticle.campaigns.resolve import load_campaign
from beamparticle.campaigns.runner import run_campaign
from beamparticle.campaigns.stage_cache import SharedStages
from beamparticle.drying import DryingConfig, simulate_drying
from beamparticle.geometry.specimen import Specimen
from beamparticle.sections import with_updates
from beamparticle.studies import shrinkage as study_shrinkage
from beamparticle.study import run_study
from tests.campaign_helpers import SMALL_DRYING, lattice_campaign, write_campaign

DRIED = (
    lattice_campaign(2, "")
    + """\
[cases.plain]
[cases.dried.shrinkage]
source = "drying"
[cases.dried.drying]
{drying}
[cases.dried_notched.specimen]
notch_depth = 0.02
[cases.dried_notched.shrinkage]
source = "drying"
[cases.dried_notched.drying]
{drying}
[cases.dried_longer.shrinkage]
source = "drying"
[cases.dried_longer.drying]
{longer}
"""
)


def test_archive_reads_back_the_same_bits(tmp_path):
    drying = DryingInput(Specimen(length=0.24, height=0.06), DryingConfig(duration=86400.0 * 5))
    result = simulate_drying(drying.specimen, drying.config)
    loaded = load_drying(drying, save_drying(result, drying, drying.path(tmp_path)))
    points = np.random.default_rng(1).uniform([0, 0], [0.24, 0.06], (50, 2))
    for time in (3600.0, result.duration):
        np.testing.assert_array_equal(
            loaded.shrinkage_strain_at(points, time), result.shrinkage_strain_at(points, time)
        )
    np.testing.assert_array_equal(loaded.step_times, result.step_times)
    assert loaded.statistics == result.statistics
    other = DryingInput(drying.specimen, DryingConfig(duration=86400.0 * 6))
    assert other.key != drying.key


def test_one_drying_per_specimen_and_section(tmp_path, monkeypatch, thread_client):
    longer = SMALL_DRYING.replace("864000.0", "1728000.0")
    path = write_campaign(tmp_path, DRIED.format(drying=SMALL_DRYING, longer=longer))
    computed, in_the_runs = [], []

    def counting(specimen, config, **options):
        computed.append(config.duration)
        return simulate_drying(specimen, config, **options)

    def forbidden(*args, **options):
        in_the_runs.append(args)
        return simulate_drying(*args, **options)

    monkeypatch.setattr(drying_cache, "simulate_drying", counting)
    monkeypatch.setattr(study_shrinkage, "simulate_drying", forbidden)
    kept, taken = [], []
    load, save = SharedStages.load, SharedStages.save

    def saving(store, key, checkpoint):
        kept.append(key)
        save(store, key, checkpoint)

    def loading(store, key):
        taken.append(key)
        return load(store, key)

    monkeypatch.setattr(SharedStages, "save", saving)
    monkeypatch.setattr(SharedStages, "load", loading)
    campaign = load_campaign(path)
    outcome = run_campaign(campaign, tmp_path / "out", client=thread_client)
    assert outcome.computed == 8 and not outcome.failures
    # dried and dried_notched dry the same rectangle the same way: one drying for both
    # cases and both seeds; dried_longer its own
    assert sorted(computed) == [864000.0, 1728000.0]
    assert not in_the_runs
    assert len(list((tmp_path / "out" / "shared").glob("drying-*.npz"))) == 2
    # their lattice shrinkage stage too (the notch is cut after it): one per seed for
    # both cases, and one per seed for dried_longer; the files go when all succeeded
    assert len(set(kept)) == len(kept) == 4
    assert len(taken) == 6 and len(set(taken)) == 4  # dried_notched found theirs
    assert not list((tmp_path / "out" / "shared").glob("stage-*.pkl"))
    # a realization that read the stored drying and shrinkage stage equals one that
    # computed its own
    monkeypatch.undo()
    alone = with_updates(campaign.config("dried_notched", "lattice"), {"seed": 2})
    run_study(alone, tmp_path / "alone")
    shared = tmp_path / "out" / "cases" / "dried_notched" / "lattice" / "seed-2"
    for name in ("force_displacement.csv", "events.csv", "drying/mass_loss.csv"):
        assert (shared / name).read_bytes() == (tmp_path / "alone" / name).read_bytes()
