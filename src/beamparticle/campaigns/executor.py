"""Realizations as dask.distributed tasks, the dryings they read computed first.

:class:`RealizationExecutor` runs a batch of realizations on a dask client: those
already complete are skipped, each shared FE drying not yet on disk is one task, and
the realizations that read it are tasks that depend on it. Each realization is seeded
by its own seed and written by its own task, so the results do not depend on the
number of workers, their order or the scheduler. A failed realization (its study
raised, or its worker died) is an outcome like the others: it never stops the batch.
The longest tasks go first, so that none is left to run alone at the end: each task's
dask priority is the mean wall time of the realizations of its model computed so far
(the calibration's tell the cases'), and within a batch the realizations that read a
drying (their shrinkage stage makes them the longest) go first, after the dryings they
wait for, and then the order given (both are part of the priority: dask runs tasks of
equal priority in no set order). Of the lattice realizations of one model and seed
that read the same drying, the first runs before the others, which may then share its
shrinkage stage (:mod:`~beamparticle.campaigns.stage_cache`); if that first task fails
(its worker died: a realization's own errors are outcomes, not failures of its task),
the others are submitted again without it and compute the stage themselves. The order
changes when a realization runs, never what it gives.
Progress (done, running, failed) goes to a :class:`~beamparticle.progress.Progress`,
and :attr:`on_group` is told when every realization of a group (a case of a model) is
over. :meth:`RealizationExecutor.cancel` (a signal received by the campaign) cancels
every task not yet over: the batches then end at once with
:class:`CampaignCancelled`, and the realizations complete stay for a resume.
"""

from __future__ import annotations

import threading
import uuid
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from beamparticle.campaigns.drying_cache import compute_drying
from beamparticle.campaigns.realization import (
    Realization,
    RealizationOutcome,
    completed_outcome,
    is_complete,
    run_realization,
)
from beamparticle.progress import NullProgress, Progress

__all__ = ["CampaignCancelled", "RealizationExecutor", "GroupOutcome", "cancelled_on_error"]

#: the priorities of one model's mean run time (s): the order of a batch breaks the ties
_TIE_SLOTS = 1_000_000


@dataclass(frozen=True)
class GroupOutcome:
    """The outcomes of the realizations of one group, all over."""

    group: str
    outcomes: tuple[RealizationOutcome, ...]

    def count(self, status: str) -> int:
        """Number of realizations with `status` (computed, skipped or failed)."""
        return sum(outcome.status == status for outcome in self.outcomes)


class CampaignCancelled(Exception):
    """The executor was cancelled: the batch ended before its realizations."""


@contextmanager
def cancelled_on_error(executor: RealizationExecutor) -> Iterator[None]:
    """Cancel `executor`'s tasks if the block raises (a signal: Ctrl-C, SIGTERM), so that
    the threads waiting on its batches end at once instead of at their batch's end."""
    try:
        yield
    except BaseException:
        executor.cancel()
        raise


def _failure(realization: Realization, error: BaseException) -> RealizationOutcome:
    message = " ".join(f"{type(error).__name__}: {error}".split())
    return RealizationOutcome(realization, "failed", message)


@dataclass
class RealizationExecutor:
    """Runs realizations on the dask `client`; the shared dryings live in `shared`.

    Attributes
    ----------
    client : distributed.Client
        Where the tasks run.
    shared : Path
        Directory of the shared dryings.
    progress : Progress
        Receives one task per batch: realizations done, running and failed.
    on_group : callable, optional
        Called with a :class:`GroupOutcome` when a group is over.
    """

    client: object
    shared: Path
    progress: Progress = field(default_factory=NullProgress)
    on_group: Callable[[GroupOutcome], None] | None = None
    computed: int = 0
    skipped: int = 0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    _seconds: dict = field(default_factory=dict, repr=False)
    _cancelled: threading.Event = field(default_factory=threading.Event, repr=False)
    _futures: set = field(default_factory=set, repr=False)

    def cancel(self) -> None:
        """Cancel every task not yet over; running and later batches end at once.

        A task already running on a worker goes on until the worker stops (the cluster
        closes), and writes its run directory whole or not at all.
        """
        self._cancelled.set()
        with self._lock:
            futures = list(self._futures)
        if futures:
            self.client.cancel(futures)

    def _mean_seconds(self, realization: Realization) -> int:
        """The mean run time (s) of the realizations of `realization`'s model so far."""
        with self._lock:
            times = self._seconds.get(realization.model, ())
            return round(sum(times) / len(times)) if times else 0

    def _priorities(self, ordered: Sequence[Realization]) -> dict[str, int]:
        """The dask priority of each realization of `ordered` (the order of submission):
        its model's mean run time, the earlier first among equals.

        Dask breaks ties between tasks of equal priority in no set order (seen: the
        last submitted first), so the order is part of the priority.
        """
        if len(ordered) >= _TIE_SLOTS:
            raise ValueError(f"at most {_TIE_SLOTS - 1} realizations per batch")
        return {
            r.name: self._mean_seconds(r) * _TIE_SLOTS + (_TIE_SLOTS - 1 - position)
            for position, r in enumerate(ordered)
        }

    def _threads(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def _submit_dryings(self, pending: Sequence[Realization], token: str, priority: int) -> dict:
        futures = {}
        for realization in pending:
            drying = realization.drying
            if drying is None or drying.key in futures or drying.path(self.shared).exists():
                continue
            futures[drying.key] = self.client.submit(
                compute_drying,
                drying,
                self.shared,
                key=f"drying-{drying.key}-{token}",
                pure=False,
                priority=priority,
            )
        return futures

    def run(
        self, realizations: Sequence[Realization], *, description: str
    ) -> list[RealizationOutcome]:
        """Run `realizations` and return their outcomes, in the order given.

        Raises :class:`CampaignCancelled` if the executor is (or gets) cancelled.
        """
        from distributed import as_completed

        if self._cancelled.is_set():
            raise CampaignCancelled

        outcomes: dict[str, RealizationOutcome] = {}
        pending = []
        for realization in realizations:
            if is_complete(realization):  # skipped, or failed if it stopped on a failure
                outcomes[realization.name] = completed_outcome(realization)
            else:
                pending.append(realization)
        with self._lock:  # batches may run side by side (one thread per calibrated model)
            self.skipped += len(realizations) - len(pending)
        groups = Counter(r.group for r in realizations)
        over: Counter = Counter(o.realization.group for o in outcomes.values())
        for group in groups:
            self._report_if_over(group, groups, over, realizations, outcomes)
        token = uuid.uuid4().hex[:8]
        # those with a shrinkage stage first (a stable sort: the given order otherwise)
        ordered = sorted(pending, key=lambda r: r.drying is None)
        priorities = self._priorities(ordered)
        # a drying goes before every task of the batch: those that read it wait for it
        dryings = self._submit_dryings(pending, token, max(priorities.values(), default=0) + 1)
        futures = {}
        # the first realization of a model, seed and drying runs the shrinkage stage
        # that the others may share (:mod:`.stage_cache`): they wait for it
        first_drier = {}
        waits_for = {}  # a realization's future: the first drier's it waits for
        for realization in ordered:
            after = self._dryings_of(realization, dryings)
            same = None
            if realization.shares_stages:
                same = (realization.model, realization.seed, realization.drying.key)
            first = first_drier.get(same)  # None is never a key
            future = self._submit(
                realization, [*after, *([first] if first else [])], token, priorities
            )
            futures[future] = realization
            if first is not None:
                waits_for[future] = first
            elif same is not None:
                first_drier[same] = future
        dryings_and_runs = [*futures, *dryings.values()]
        with self._lock:
            self._futures.update(dryings_and_runs)
        if self._cancelled.is_set():  # cancelled while this batch was being submitted
            self.client.cancel(dryings_and_runs)
        failed = done = 0
        erred = set()  # the keys of the tasks that raised (their futures are released)
        task = self.progress.start(description, total=len(pending))
        task.update(0, done=0, running=min(len(pending), self._threads()), failed=0)
        completed = as_completed(futures)
        try:
            for future in completed:
                if self._cancelled.is_set():
                    raise CampaignCancelled
                realization = futures.pop(future)
                try:
                    outcome = future.result()
                except Exception as error:  # the worker died, or the drying failed
                    erred.add(future.key)
                    first = waits_for.pop(future, None)
                    after = self._dryings_of(realization, dryings)
                    first_erred = first is not None and (
                        first.key in erred or first.status == "error"
                    )
                    if first_erred and not any(d.status == "error" for d in after):
                        # it failed with the first drier it waited for (whose worker
                        # died): it runs its shrinkage stage itself
                        future.release()
                        retry = self._submit(realization, after, f"{token}-again", priorities)
                        futures[retry] = realization
                        with self._lock:
                            self._futures.add(retry)
                            dryings_and_runs.append(retry)
                        completed.add(retry)
                        continue
                    outcome = _failure(realization, error)
                future.release()
                done += 1
                outcomes[realization.name] = outcome
                failed += outcome.status == "failed"
                with self._lock:
                    self.computed += outcome.status == "computed"
                    if outcome.status == "computed":
                        self._seconds.setdefault(realization.model, []).append(outcome.seconds)
                task.update(
                    done,
                    done=done - failed,
                    running=min(len(pending) - done, self._threads()),
                    failed=failed,
                )
                over[realization.group] += 1
                self._report_if_over(realization.group, groups, over, realizations, outcomes)
        finally:
            task.close()
            with self._lock:
                self._futures.difference_update(dryings_and_runs)
        return [outcomes[r.name] for r in realizations]

    @staticmethod
    def _dryings_of(realization: Realization, dryings: dict) -> list:
        """The futures of the dryings `realization` reads that are computed in its batch."""
        drying = realization.drying
        return [dryings[drying.key]] if drying is not None and drying.key in dryings else []

    def _submit(self, realization: Realization, after: Sequence, token: str, priorities: dict):
        """Submit `realization` as a task run after the futures `after`, at its priority
        of `priorities`."""
        return self.client.submit(
            run_realization,
            realization,
            self.shared,
            *after,
            key=f"{realization.name}-{token}",
            pure=False,
            priority=priorities[realization.name],
        )

    def _report_if_over(self, group, groups, over, realizations, outcomes) -> None:
        if self.on_group is None or over[group] != groups[group]:
            return
        members = tuple(outcomes[r.name] for r in realizations if r.group == group)
        self.on_group(GroupOutcome(group, members))
