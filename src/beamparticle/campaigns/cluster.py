"""The dask client of a campaign: a local cluster by default, or an existing scheduler.

:func:`campaign_client` starts a :class:`distributed.LocalCluster` of single-threaded
worker processes (one per core by default; dask starts them with one BLAS thread,
``OPENBLAS_NUM_THREADS=1``), or connects to a running scheduler (``tcp://host:port``:
a ``dask scheduler`` and ``dask worker`` processes started by the user, on one
machine or many). Each task limits BLAS to one thread itself as well, so workers
started elsewhere behave the same.

The local workers start without dask's ``MALLOC_TRIM_THRESHOLD_=65536``. Set, it fixes
glibc's mmap threshold at 128 KiB, so that every array above it is mapped and unmapped
again, its pages faulted in afresh each time: a realization of the reference study
then spent 35-42 % of its time in the kernel (against 10 % run alone). Workers started
by the user (``dask worker``) get it from their nanny, unless started with
``--no-nanny`` (docs/campaigns.md).

An existing scheduler is checked before the client connects (:func:`check_scheduler`):
its address, then a TCP connection, then dask's handshake, each within
:data:`CONNECT_TIMEOUT`, so that an address where something else listens (a web
server, a silent port, a server that sends other bytes) or a ``tls://`` address
without a security configuration ends with one line naming the address, not a hang.
A local cluster has at most one worker per core (:func:`check_workers`).
"""

from __future__ import annotations

import asyncio
import logging
import os
import socket
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from beamparticle.errors import InputError

__all__ = [
    "campaign_client",
    "check_scheduler",
    "check_scheduler_address",
    "check_workers",
    "default_workers",
]

#: seconds to wait for an existing scheduler: its TCP connection, then dask's handshake
CONNECT_TIMEOUT = 10
#: the address schemes of a scheduler
SCHEMES = ("tcp", "tls")
#: the option that names a scheduler, in messages
SCHEDULER_KEY = "--scheduler"
#: where a local cluster's scheduler serves its HTTP routes: loopback, a free port
LOOPBACK_ANY_PORT = "127.0.0.1:0"


def default_workers() -> int:
    """One worker per core available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def check_workers(workers: int | None) -> None:
    """Raise naming ``--workers`` unless `workers` (None: one per core) is between 1 and
    the cores available: more worker processes than cores compute nothing faster, and
    thousands of them overload the machine before the first task."""
    if workers is None:
        return
    cores = default_workers()
    if not 1 <= workers <= cores:
        raise InputError(
            f"expected 1 to {cores} (the cores available to this process), got {workers}",
            key="--workers",
        )


def check_scheduler_address(address: str) -> tuple[str, str, int]:
    """Return ``(scheme, host, port)`` of `address` (``tcp://HOST:PORT``); raise naming
    ``--scheduler`` if it is not of that form."""
    expected = f"expected an address such as tcp://HOST:PORT or tls://HOST:PORT, got {address!r}"
    scheme, _, location = address.partition("://")
    host, _, port = location.rpartition(":")
    host = host.strip("[]")  # an IPv6 address in brackets
    if scheme not in SCHEMES or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(expected, key=SCHEDULER_KEY)
    return scheme, host, int(port)


def _connection_args(scheme: str, address: str) -> dict:
    """dask's connection arguments for `address` (its security configuration)."""
    from distributed.security import Security

    arguments = Security().get_connection_args("client")
    if scheme == "tls" and arguments.get("ssl_context") is None:
        raise InputError(
            f"{address}: a tls:// scheduler needs a dask security configuration (the "
            "distributed.comm.tls keys: ca-file, and the client's cert and key), and none "
            "is set; configure it, or use tcp://",
            key=SCHEDULER_KEY,
        )
    return arguments


def _reach(host: str, port: int, address: str, timeout: float) -> None:
    """Open and close a TCP connection to `host`:`port`, or raise saying why not."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except socket.gaierror as error:
        reason = f"cannot resolve the host {host!r} ({error.strerror})"
    except TimeoutError:
        reason = f"no answer within {timeout:g} s (a wrong host, or a firewall)"
    except ConnectionRefusedError:
        reason = "nothing listens there (connection refused): is the scheduler started?"
    except OSError as error:
        reason = f"cannot connect ({error.strerror or error})"
    else:
        return
    raise InputError(f"{address}: {reason}", key=SCHEDULER_KEY)


def _handshake(address: str, arguments: dict, timeout: float) -> None:
    """Open a dask connection to `address` (its handshake both ways), or raise."""
    from distributed.comm import connect

    async def shake() -> None:
        comm = await connect(address, timeout=timeout, **arguments)
        await comm.close()

    outcome: list[BaseException | None] = []

    def run() -> None:
        try:
            asyncio.run(asyncio.wait_for(shake(), timeout))
        except BaseException as error:  # handed to the caller's thread
            outcome.append(error)
        else:
            outcome.append(None)

    # a daemon thread of its own: the caller may be inside an event loop (a notebook),
    # and an interrupt of the caller does not wait for it
    thread = threading.Thread(target=run, name="scheduler-handshake", daemon=True)
    thread.start()
    thread.join(timeout + 5)
    error = outcome[0] if outcome else TimeoutError()
    if error is None:
        return
    if isinstance(error, TimeoutError):
        reason = f"accepted the connection but sent no dask handshake within {timeout:g} s"
    else:  # any decoding failure means another protocol
        reason = f"answered, but not in dask's protocol ({type(error).__name__})"
    raise InputError(f"{address}: {reason}: is it a dask scheduler?", key=SCHEDULER_KEY)


def check_scheduler(address: str, *, timeout: float | None = None) -> dict:
    """Check that a dask scheduler answers at `address`; return the connection arguments.

    The address, then a TCP connection (`timeout`, default :data:`CONNECT_TIMEOUT` s),
    then dask's handshake (the same again): any failure raises
    :class:`~beamparticle.errors.InputError` naming ``--scheduler``, the address and
    what was wrong.
    """
    timeout = CONNECT_TIMEOUT if timeout is None else timeout
    scheme, host, port = check_scheduler_address(address)
    arguments = _connection_args(scheme, address)
    _reach(host, port, address, timeout)
    _handshake(address, arguments, timeout)
    return arguments


@contextmanager
def campaign_client(
    *, workers: int | None = None, scheduler: str | None = None, processes: bool = True
) -> Iterator[object]:
    """Yield a dask client: to `scheduler` if given, else on a new local cluster.

    The local cluster has `workers` single-threaded workers (default
    :func:`default_workers`), processes unless `processes` is false (threads of this
    process: for tests and notebooks). Raises
    :class:`~beamparticle.errors.InputError` if the scheduler cannot be reached.
    """
    from distributed import Client, LocalCluster

    if scheduler is not None:
        check_scheduler(scheduler)
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except Exception as error:  # it shook hands, but is no scheduler (a worker)
            reason = " ".join(str(error).split()) or type(error).__name__
            raise InputError(
                f"{scheduler}: answered dask's handshake, but not as a scheduler ({reason}): "
                "is it a worker's address?",
                key=SCHEDULER_KEY,
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
    if processes:
        check_workers(workers)
    import dask

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {})
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        cluster = LocalCluster(
            n_workers=workers or default_workers(),
            threads_per_worker=1,
            processes=processes,
            # no dashboard; the scheduler's own HTTP routes on a free loopback port,
            # not on 8787 (taken by another cluster, dask would warn and move)
            dashboard_address=LOOPBACK_ANY_PORT,
            scheduler_kwargs={"dashboard": False},
            silence_logs=logging.ERROR,
        )
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()
