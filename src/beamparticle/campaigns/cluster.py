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
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from contextlib import contextmanager

from beamparticle.errors import InputError

__all__ = ["campaign_client", "default_workers"]

#: seconds to wait for an existing scheduler
CONNECT_TIMEOUT = 10
#: where a local cluster's scheduler serves its HTTP routes: loopback, a free port
LOOPBACK_ANY_PORT = "127.0.0.1:0"


def default_workers() -> int:
    """One worker per core available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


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
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as error:
            raise InputError(
                f"cannot connect to the dask scheduler: {error}", key="--scheduler"
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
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
