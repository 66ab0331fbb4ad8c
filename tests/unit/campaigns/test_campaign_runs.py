"""Whole campaigns through the command: resume after SIGKILL or SIGTERM, and an external
dask cluster.

Each must give the outputs of an uninterrupted campaign on the default local cluster,
bit for bit (the aggregated tables and figures, and every run's tables).
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from tests.campaign_helpers import TWO_CASES, complete_runs, outputs, write_campaign
from tests.cli_helpers import beamparticle

REALIZATIONS = 3  # per case: 6 runs


def command(path, out, *options):
    return [
        sys.executable,
        "-m",
        "beamparticle.cli",
        "campaign",
        str(path),
        "--out",
        str(out),
        *options,
    ]


@pytest.fixture(scope="module")
def campaign_file(tmp_path_factory):
    return write_campaign(
        tmp_path_factory.mktemp("campaign"), TWO_CASES.format(realizations=REALIZATIONS)
    )


@pytest.fixture(scope="module")
def reference(campaign_file):
    """An uninterrupted campaign on the default local cluster (two workers)."""
    out = campaign_file.parent / "reference"
    result = beamparticle("campaign", campaign_file, "--out", out, "--workers", "2")
    assert result.returncode == 0, result.stderr
    assert f"cases/notched/lattice: {REALIZATIONS} computed" in result.stdout
    return out


def computed(out: Path) -> int:
    return json.loads((out / "timing.json").read_text())["computed"]


def start_campaign(campaign_file, out: Path, stderr=subprocess.DEVNULL) -> subprocess.Popen:
    """Start the campaign on one local worker, its output to the void (or `stderr`)."""
    return subprocess.Popen(
        command(campaign_file, out, "--workers", "1"),
        stdout=subprocess.DEVNULL,
        stderr=stderr,
        text=True,
    )


def wait_for_runs(process, out: Path, count: int, on_wait=lambda: None) -> None:
    """Wait until `count` realizations of the campaign `process` are complete."""
    deadline = time.monotonic() + 120
    while len(complete_runs(out)) < count and process.poll() is None:
        assert time.monotonic() < deadline, "the campaign did not start"
        on_wait()
        time.sleep(0.02)


def test_killed_campaign_resumes_with_the_missing_runs_only(campaign_file, reference):
    out = campaign_file.parent / "killed"
    process = start_campaign(campaign_file, out)
    children = []

    def note_children():
        if not children:
            children.extend(psutil.Process(process.pid).children(recursive=True))

    try:
        wait_for_runs(process, out, 2, note_children)
        children[:] = psutil.Process(process.pid).children(recursive=True)
        os.kill(process.pid, signal.SIGKILL)
        process.wait()
        # the workers go with the campaign that started them
        gone, alive = psutil.wait_procs(children, timeout=15)
        assert not alive, f"workers left running: {alive}"
    finally:
        for child in children:
            if child.is_running():
                child.kill()
    done = len(complete_runs(out))
    assert 2 <= done < 2 * REALIZATIONS
    assert not (out / "cases.csv").exists()
    result = beamparticle("campaign", campaign_file, "--out", out, "--resume", "--workers", "2")
    assert result.returncode == 0, result.stderr
    assert computed(out) == 2 * REALIZATIONS - done
    assert f"{done} complete already" in result.stdout
    assert not list(out.glob("**/.seed-*.partial"))
    assert outputs(out) == outputs(reference)
    # resuming a complete campaign computes nothing and changes nothing
    again = beamparticle("campaign", campaign_file, "--out", out, "--resume", "--workers", "1")
    assert again.returncode == 0 and computed(out) == 0
    assert outputs(out) == outputs(reference)


def test_terminated_campaign_stops_at_once_and_resumes(campaign_file, reference):
    """SIGTERM (a batch job's time limit) ends the campaign without running its batch on."""
    out = campaign_file.parent / "terminated"
    process = start_campaign(campaign_file, out, stderr=subprocess.PIPE)
    try:
        wait_for_runs(process, out, 1)
        at_signal = len(complete_runs(out))
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 128 + signal.SIGTERM, stderr
    assert "realizations complete are kept" in stderr and "--resume" in stderr
    # the realizations then running may finish; the rest of the batch never starts
    done = len(complete_runs(out))
    assert at_signal <= done <= at_signal + 2 < 2 * REALIZATIONS
    assert not (out / "cases.csv").exists()
    result = beamparticle("campaign", campaign_file, "--out", out, "--resume", "--workers", "2")
    assert result.returncode == 0, result.stderr
    assert computed(out) == 2 * REALIZATIONS - done
    assert outputs(out) == outputs(reference)


def dask_command(name: str) -> list[str]:
    script = Path(sys.executable).with_name("dask")
    return (
        [str(script), name]
        if script.exists()
        else [sys.executable, "-m", "distributed.cli.dask_" + name]
    )


def test_external_scheduler_and_worker_give_the_same_bits(campaign_file, reference, tmp_path):
    scheduler_file = tmp_path / "scheduler.json"
    environment = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": environment}
    scheduler = subprocess.Popen(
        [
            *dask_command("scheduler"),
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(scheduler_file),
        ],
        **quiet,
    )
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists():
            assert time.monotonic() < deadline and scheduler.poll() is None, "no scheduler"
            time.sleep(0.1)
        time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        worker = subprocess.Popen(
            [
                *dask_command("worker"),
                address,
                "--nthreads",
                "1",
                "--nworkers",
                "1",
                "--no-dashboard",
            ],
            **quiet,
        )
        out = tmp_path / "remote"
        result = beamparticle("campaign", campaign_file, "--out", out, "--scheduler", address)
        assert result.returncode == 0, result.stderr
        assert json.loads((out / "timing.json").read_text())["scheduler"] == address
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
    assert outputs(out) == outputs(reference)


def test_local_workers_start_without_dask_s_malloc_trim_threshold():
    """Set, it maps and unmaps every array above 128 KiB: a third of the time in the kernel."""
    import dask
    import distributed  # noqa: F401  (its defaults enter dask's configuration on import)

    from beamparticle.campaigns.cluster import campaign_client

    before = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}))
    with campaign_client(workers=1) as client:
        environ = client.run(lambda: dict(os.environ))
    (worker_environ,) = environ.values()
    assert "MALLOC_TRIM_THRESHOLD_" not in worker_environ
    assert worker_environ["OPENBLAS_NUM_THREADS"] == "1"  # the rest of dask's is kept
    # and dask's setting is as it was for what comes after
    assert dask.config.get("distributed.nanny.pre-spawn-environ", default={}) == before


def test_a_local_cluster_serves_on_a_free_loopback_port_when_8787_is_taken():
    """Two campaigns at once (or a user's own cluster) hold dask's default port: the
    next cluster neither warns nor listens on every interface."""
    import contextlib
    import socket
    import warnings

    from beamparticle.campaigns.cluster import campaign_client

    with socket.socket() as taken:
        with contextlib.suppress(OSError):  # held already (another cluster): the case
            taken.bind(("127.0.0.1", 8787))
            taken.listen()
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with campaign_client(workers=1, processes=False) as client:
                bound = client.run_on_scheduler(
                    lambda dask_scheduler: [  # tornado's listening sockets
                        s.getsockname()[:2] for s in dask_scheduler.http_server._sockets.values()
                    ]
                )
    (host, port), *_ = bound
    assert {address for address, _ in bound} == {"127.0.0.1"}
    assert port != 8787
