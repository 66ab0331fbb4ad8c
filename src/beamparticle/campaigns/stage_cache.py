"""The lattice shrinkage stages shared by the realizations of a campaign, kept on disk.

The dried and the notched-after-drying cases of one seed dry the same mesh the same
way: the notch is cut after drying, so their shrinkage stage is the same, bit for bit.
:class:`SharedStages` is the
:class:`~beamparticle.lattice.bending.StageCheckpoints` a campaign passes to
:func:`beamparticle.study.run_study`: the first realization to run a stage keeps the
solver's state at its end in ``stage-<fingerprint>.pkl``, and a later one with the same
fingerprint (:meth:`~beamparticle.lattice.fracture.FractureSolver.fingerprint`: the
mesh, the laws, the eigenstrains and the stage) goes on from it instead of computing it
again. The files are pickles written by the campaign itself, read only by it; a
campaign whose realizations all succeeded removes them at its end (a resume that
reruns a failed realization would read them).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from beamparticle.io.rundir import write_atomically

__all__ = ["SharedStages"]


@dataclass(frozen=True)
class SharedStages:
    """Checkpoints of shared lattice stages in `directory`, one file per fingerprint."""

    directory: Path

    def path(self, key: str) -> Path:
        """The file of the checkpoint `key`."""
        return Path(self.directory) / f"stage-{key}.pkl"

    def load(self, key: str) -> bytes | None:
        """The checkpoint `key`, or None if no realization has kept it yet."""
        try:
            return self.path(key).read_bytes()
        except FileNotFoundError:
            return None

    def save(self, key: str, checkpoint: bytes) -> None:
        """Keep `checkpoint` under `key` (atomically: a reader sees it whole or not)."""
        path = self.path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(path, lambda staged: staged.write_bytes(checkpoint))

    def clear(self) -> None:
        """Remove every checkpoint kept in the directory."""
        for path in Path(self.directory).glob("stage-*.pkl"):
            path.unlink(missing_ok=True)
