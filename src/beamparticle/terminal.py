"""The terminal side of the command line: progress bars, logging, errors and exit codes.

The library reports progress through :mod:`beamparticle.progress` and never draws;
the commands pass :class:`RichProgress`, which draws rich progress bars on standard
error. Every error caused by the user ends a command through :func:`fail`: one line on
standard error and exit code 2.
"""

from __future__ import annotations

import logging
import time
from typing import Any

import typer

__all__ = [
    "EXIT_INPUT_ERROR",
    "EXIT_COMPUTATION_ERROR",
    "fail",
    "RichProgress",
    "configure_logging",
]

EXIT_INPUT_ERROR = 2
EXIT_COMPUTATION_ERROR = 1


class Interrupted(BaseException):
    """A signal received (Ctrl-C, SIGTERM, SIGHUP): unwinds the run, which removes what
    it was writing (typer would turn a KeyboardInterrupt into a silent exit)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def fail(message: str) -> None:
    """Print `message` as an error and exit with code 2."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(EXIT_INPUT_ERROR)


class RichProgress:
    """Progress bars drawn with rich on standard error (the library's Progress protocol).

    A task with a total shows a bar, the share done and the time left; without one, the
    time spent and its status fields, in a terminal and in a Jupyter notebook. When
    standard error is neither (a batch job), no bar is drawn: one line is printed when
    a task starts and one when it ends, with its time and last status.
    """

    def __init__(self) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            Progress,
            TaskProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._console = Console(stderr=True)
        # a terminal, or a Jupyter notebook (rich draws its bars there too)
        self._live = self._console.is_terminal or self._console.is_jupyter
        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            TaskProgressColumn(),
            TimeElapsedColumn(),
            TimeRemainingColumn(compact=True),
            TextColumn("{task.fields[status]}"),
            console=self._console,
            transient=False,
            disable=not self._live,
        )

    def __enter__(self) -> RichProgress:
        # batch mode never starts the live display (older rich ends it with a blank line)
        if self._live:
            self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._live:
            self._progress.stop()

    def start(self, description: str, total: float | None = None) -> _RichTask:
        task_id = self._progress.add_task(description, total=total, status="")
        if not self._live:
            self._console.print(f"{description}: started", highlight=False)
        return _RichTask(self._progress, task_id, None if self._live else self._console)


class _RichTask:
    def __init__(self, progress, task_id, console=None) -> None:
        self._progress = progress
        self._id = task_id
        self._console = console  # batch mode: print a line at the end
        self._started = time.perf_counter()
        self._last = ""

    def _status(self, fields: dict[str, Any]) -> dict[str, str]:
        if not fields:
            return {}
        parts = []
        for key, value in fields.items():
            text = f"{value:.4g}" if isinstance(value, float) else str(value)
            parts.append(f"{key.replace('_', ' ')} {text}")
        self._last = "  ".join(parts)
        return {"status": self._last}

    def advance(self, amount: float = 1, **fields: Any) -> None:
        self._progress.update(self._id, advance=amount, **self._status(fields))

    def update(self, completed: float | None = None, **fields: Any) -> None:
        self._progress.update(self._id, completed=completed, **self._status(fields))

    def close(self) -> None:
        task = self._progress.tasks[self._id]
        if task.total is not None and not task.finished:
            self._progress.update(self._id, total=task.completed)
        if self._console is not None:
            spent = time.perf_counter() - self._started
            self._console.print(
                f"{task.description}: done in {spent:.1f} s  {self._last}".rstrip(),
                highlight=False,
            )
            self._console = None

    def __enter__(self) -> _RichTask:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def configure_logging(verbose: bool) -> None:
    logging.basicConfig(
        level=logging.INFO if verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    # scikit-fem logs every assembly at INFO: keep it quiet unless it warns
    logging.getLogger("skfem").setLevel(logging.WARNING)
