"""A dask cluster of this test on 127.0.0.1: a worker's address is no scheduler, and a
scheduler lost in the middle of a campaign ends it in one line with its realizations
kept, so that ``--resume`` goes on (the listeners that are no dask at all are in
tests/examples/test_bad_input_catalogue.py)."""

import json
import os
import subprocess
import sys
import time

import pytest

from tests.campaign_helpers import TWO_CASES, complete_runs, write_campaign
from tests.cli_helpers import beamparticle
from tests.unit.campaigns.test_campaign_runs import dask_command

pytestmark = pytest.mark.heavy


def _started(command: list[str], **options) -> subprocess.Popen:
    return subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "OPENBLAS_NUM_THREADS": "1"},
        **options,
    )


def _stopped(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()


def _address(scheduler_file, process) -> str:
    deadline = time.monotonic() + 60
    while not scheduler_file.exists():
        assert time.monotonic() < deadline and process.poll() is None, "no scheduler"
        time.sleep(0.1)
    time.sleep(0.2)
    return json.loads(scheduler_file.read_text())["address"]


def test_a_worker_s_address_and_a_lost_scheduler(tmp_path):
    campaign = write_campaign(tmp_path, TWO_CASES.format(realizations=4))
    scheduler_file = tmp_path / "scheduler.json"
    scheduler = _started(
        [
            *dask_command("scheduler"),
            *("--host", "127.0.0.1", "--port", "0", "--no-dashboard"),
            *("--scheduler-file", str(scheduler_file)),
        ]
    )
    worker = None
    try:
        address = _address(scheduler_file, scheduler)
        worker = _started(
            [
                *dask_command("worker"),
                address,
                *("--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard", "--no-nanny"),
            ]
        )
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(1, timeout=60)
            (worker_address,) = client.scheduler_info()["workers"]
        refused = beamparticle(
            "campaign", campaign, "--out", tmp_path / "o", "--scheduler", worker_address
        )
        assert refused.returncode == 2, refused.stderr
        assert (
            f"--scheduler: {worker_address}: answered dask's handshake, but not as a "
            in refused.stderr
        )
        assert len(refused.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()

        out = tmp_path / "out"
        running = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "beamparticle.cli",
                "campaign",
                str(campaign),
                "--out",
                str(out),
                "--scheduler",
                address,
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        deadline = time.monotonic() + 120
        while not complete_runs(out) and running.poll() is None:
            assert time.monotonic() < deadline, "the campaign did not start"
            time.sleep(0.05)
        _stopped(scheduler)
        started = time.monotonic()
        _, stderr = running.communicate(timeout=60)
        assert time.monotonic() - started < 30
    finally:
        for process in (worker, scheduler):
            if process is not None:
                _stopped(process)
    assert running.returncode == 1, stderr
    assert "Traceback" not in stderr
    # after the progress lines of a batch run, one line
    lines = [line for line in stderr.splitlines() if not line.startswith("realizations: ")]
    assert len(lines) == 1, stderr
    (error,) = lines
    assert error.startswith(f"error: lost the connection to the dask scheduler {address} (")
    assert (
        f"the realizations complete are kept in {out}: run the same command with --resume" in error
    )
    kept = complete_runs(out)
    assert kept and not (out / "cases.csv").exists()
    # the campaign goes on where it stopped, here on a local cluster
    resumed = beamparticle("campaign", campaign, "--out", out, "--resume", "--workers", "1")
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads((out / "timing.json").read_text())["computed"] == 8 - len(kept)
