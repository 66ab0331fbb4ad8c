"""The order in which the executor hands realizations to dask (longest first), and its
cancellation."""

import threading
import time
from dataclasses import dataclass
from pathlib import Path

import distributed
import pytest

from beamparticle.campaigns import executor as executor_module
from beamparticle.campaigns.executor import CampaignCancelled, RealizationExecutor
from beamparticle.campaigns.realization import Realization, RealizationOutcome


@dataclass(frozen=True)
class Drying:
    """Stands for a DryingInput: a key and where its archive goes."""

    key: str

    def path(self, directory) -> Path:
        return Path(directory) / f"drying-{self.key}.npz"


class DoneFuture:
    def __init__(self, value):
        self._value = value

    def result(self):
        return self._value

    def release(self):
        pass


class RecordingClient:
    """Runs each task at once and records its name and dask priority, in order."""

    def __init__(self):
        self.submitted = []
        self.futures = []

    def nthreads(self):
        return {"worker": 1}

    def submit(self, function, *arguments, key, pure, priority=0):
        self.submitted.append((key.rsplit("-", 1)[0], priority))
        future = DoneFuture(function(*arguments))
        future.key = key.rsplit("-", 1)[0]
        future.after = [a.key for a in arguments[2:] if isinstance(a, DoneFuture)]
        self.futures.append(future)
        return future


def realization(tmp_path, model, case, seed, drying=None, shares_stages=False):
    group = f"cases/{case}/{model}"
    return Realization(
        group,
        case,
        model,
        seed,
        None,
        False,
        tmp_path / group / f"seed-{seed}",
        drying,
        shares_stages,
    )


@pytest.fixture
def client(monkeypatch):
    seconds = {"lattice": 2.0, "continuum": 300.0}

    def fake_run(realization, shared, *after):
        return RealizationOutcome(realization, "computed", seconds=seconds[realization.model])

    monkeypatch.setattr(executor_module, "run_realization", fake_run)
    monkeypatch.setattr(executor_module, "compute_drying", lambda drying, shared: None)
    monkeypatch.setattr(distributed, "as_completed", lambda futures: list(futures))
    return RecordingClient()


def order_of(submitted):
    """The task names from the highest dask priority to the lowest."""
    return [name for name, _ in sorted(submitted, key=lambda item: -item[1])]


def test_longest_realizations_are_given_the_highest_priority(client, tmp_path):
    executor = RealizationExecutor(client, tmp_path / "shared")
    dried = Drying("abc")
    first = [realization(tmp_path, "lattice", "unnotched", 1)]
    first.append(realization(tmp_path, "continuum", "unnotched", 1))
    outcomes = executor.run(first, description="calibration")
    assert [o.realization for o in outcomes] == first
    # nothing measured yet: the order given, as priorities (dask breaks ties in no set
    # order)
    assert order_of(client.submitted) == [r.name for r in first]
    assert len({p for _, p in client.submitted}) == 2
    client.submitted.clear()
    batch = [
        realization(tmp_path, "lattice", "notched", 1),
        realization(tmp_path, "lattice", "dried", 1, dried),
        realization(tmp_path, "lattice", "dried", 2, dried),
        realization(tmp_path, "continuum", "notched", 1),
        realization(tmp_path, "continuum", "dried", 1, dried),
        realization(tmp_path, "continuum", "notched_dried", 1, dried),
    ]
    outcomes = executor.run(batch, description="cases")
    assert [o.realization for o in outcomes] == batch  # the outcomes in the order given
    # the drying before all that wait for it; then the model that took 300 s before the
    # one that took 2 s; within a model, the realizations that read the drying first,
    # then the order given
    assert order_of(client.submitted) == [
        "drying-abc",
        "cases/dried/continuum/seed-1",
        "cases/notched_dried/continuum/seed-1",
        "cases/notched/continuum/seed-1",
        "cases/dried/lattice/seed-1",
        "cases/dried/lattice/seed-2",
        "cases/notched/lattice/seed-1",
    ]
    assert len({p for _, p in client.submitted}) == len(batch) + 1  # no ties


def test_realizations_of_one_seed_and_drying_wait_for_the_first_to_share_its_stage(
    client, tmp_path
):
    executor = RealizationExecutor(client, tmp_path / "shared")
    dried, other = Drying("abc"), Drying("def")
    batch = [
        realization(tmp_path, "lattice", "dried", 1, dried, True),
        realization(tmp_path, "lattice", "dried", 2, dried, True),
        realization(tmp_path, "lattice", "dried_notched", 1, dried, True),
        realization(tmp_path, "lattice", "dried_notched", 2, dried, True),
        realization(tmp_path, "lattice", "dried_longer", 1, other, True),
        realization(tmp_path, "continuum", "dried", 1, dried),
        realization(tmp_path, "continuum", "dried_notched", 1, dried),
    ]
    executor.run(batch, description="cases")
    after = {future.key: future.after for future in client.futures}
    assert after["cases/dried_notched/lattice/seed-1"] == [
        "drying-abc",
        "cases/dried/lattice/seed-1",
    ]
    assert after["cases/dried_notched/lattice/seed-2"] == [
        "drying-abc",
        "cases/dried/lattice/seed-2",
    ]
    # the first of each seed and drying waits for its drying only
    assert after["cases/dried/lattice/seed-1"] == ["drying-abc"]
    assert after["cases/dried_longer/lattice/seed-1"] == ["drying-def"]
    # the FE model shares no stage: its cases do not wait for each other
    assert after["cases/dried_notched/continuum/seed-1"] == ["drying-abc"]


def test_a_cancelled_executor_ends_its_batch_at_once(thread_client, tmp_path, monkeypatch):
    """cancel() (a signal received) ends the batch: the tasks not started never start."""

    def slow_run(realization, shared, *after):  # the task may be a copy: it leaves a file
        (tmp_path / f"started-{realization.seed}").touch()
        time.sleep(0.2)
        return RealizationOutcome(realization, "computed", seconds=0.2)

    monkeypatch.setattr(executor_module, "run_realization", slow_run)
    executor = RealizationExecutor(thread_client, tmp_path / "shared")
    batch = [realization(tmp_path, "lattice", "plain", seed) for seed in range(1, 41)]
    timer = threading.Timer(0.3, executor.cancel)
    timer.start()
    with pytest.raises(CampaignCancelled):
        executor.run(batch, description="cases")
    timer.join()
    time.sleep(0.5)  # the tasks then running end; no other starts
    started = list(tmp_path.glob("started-*"))
    assert 2 <= len(started) <= 6  # of 40, two workers: about 4 had started
    with pytest.raises(CampaignCancelled):  # and so does any later batch
        executor.run(batch[:1], description="more")


def test_realizations_whose_first_drier_failed_run_their_stage_themselves(
    thread_client, tmp_path, monkeypatch
):
    """The first realization of a seed and drying dies (its task fails, as when its
    worker is killed): those that waited for it to share its stage run without it."""

    def run(realization, shared, *after):
        if realization.case == "dried":  # the first drier
            raise RuntimeError("worker killed")
        return RealizationOutcome(realization, "computed", seconds=0.01)

    monkeypatch.setattr(executor_module, "run_realization", run)
    monkeypatch.setattr(executor_module, "compute_drying", lambda drying, shared: None)
    executor = RealizationExecutor(thread_client, tmp_path / "shared")
    dried = Drying("abc")
    batch = [
        realization(tmp_path, "lattice", "dried", 1, dried, True),
        realization(tmp_path, "lattice", "dried_notched", 1, dried, True),
        realization(tmp_path, "lattice", "dried_longer", 1, dried, True),
    ]
    outcomes = executor.run(batch, description="cases")
    assert [o.status for o in outcomes] == ["failed", "computed", "computed"]
    assert "worker killed" in outcomes[0].error
    assert executor.computed == 2


def test_a_failed_drying_fails_the_realizations_that_read_it(thread_client, tmp_path, monkeypatch):
    """Not retried: without their drying they cannot run."""

    def broken_drying(drying, shared):
        raise RuntimeError("drying failed")

    runs = []

    def run(realization, shared, *after):
        runs.append(realization.name)
        return RealizationOutcome(realization, "computed", seconds=0.01)

    monkeypatch.setattr(executor_module, "run_realization", run)
    monkeypatch.setattr(executor_module, "compute_drying", broken_drying)
    executor = RealizationExecutor(thread_client, tmp_path / "shared")
    dried = Drying("abc")
    batch = [
        realization(tmp_path, "lattice", "dried", 1, dried, True),
        realization(tmp_path, "lattice", "dried_notched", 1, dried, True),
    ]
    outcomes = executor.run(batch, description="cases")
    assert [o.status for o in outcomes] == ["failed", "failed"]
    assert all("drying failed" in o.error for o in outcomes)
    assert runs == []


def _die_if_first(realization, shared, *after):
    """A realization task whose worker process dies if it is the first drier."""
    import os

    if realization.case == "dried":
        os._exit(1)
    return RealizationOutcome(realization, "computed", seconds=0.01)


def test_realizations_run_when_the_worker_of_their_first_drier_dies(tmp_path, monkeypatch):
    """The same with a real worker process killed, once (no retry of the killed task)."""
    import sys

    import cloudpickle
    import dask

    from beamparticle.campaigns.cluster import campaign_client

    module = sys.modules[__name__]
    cloudpickle.register_pickle_by_value(module)  # the workers need not import the tests
    monkeypatch.setattr(executor_module, "run_realization", _die_if_first)
    dried = Drying("abc")
    (tmp_path / "shared").mkdir()
    dried.path(tmp_path / "shared").touch()  # computed before: no drying task
    batch = [
        realization(tmp_path, "lattice", "dried", 1, dried, True),
        realization(tmp_path, "lattice", "dried_notched", 1, dried, True),
    ]
    try:
        with (
            dask.config.set({"distributed.scheduler.allowed-failures": 0}),
            campaign_client(workers=1) as client,
        ):
            outcomes = RealizationExecutor(client, tmp_path / "shared").run(
                batch, description="cases"
            )
    finally:
        cloudpickle.unregister_pickle_by_value(module)
    assert [o.status for o in outcomes] == ["failed", "computed"]
    assert "KilledWorker" in outcomes[0].error
