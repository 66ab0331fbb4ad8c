"""When a loading test is over: its force fallen past the peak, or a free motion.

Two rules of the fracture solver (:mod:`beamparticle.lattice.fracture`), kept apart
from its event loop:

* :func:`force_fraction_end`: past the peak (a load parameter at least
  ``post_peak_factor`` times that of the largest stable force), with the force below
  ``stop_force_fraction`` of the peak, the test ends unless something can still carry
  the loading plate: the plate bearing on a specimen that resists with a good part
  (that fraction) of its initial stiffness, or the specimen under a plate that let go
  of it keeping that fraction of its stiffness there at the start of the stage
  (:class:`LoadPathWatch`, :mod:`beamparticle.lattice.load_path`). An avalanche that
  unloads the plate therefore does not end a test whose beam can still carry load.
* :func:`stop_on_free_motion`: the stop reason and its sentence when a part too large
  to release can move freely (:mod:`beamparticle.lattice.free_parts`).
* :func:`stop_without_convergence`: the same when the solver finds no next state (the
  contact states cycle): a test whose specimen has broken through is over
  (``no_load_path``); any other run has failed (``no_convergence``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from beamparticle.lattice.load_path import load_path_stiffness
from beamparticle.lattice.mechanisms import NoLoadPathError
from beamparticle.stopping import StopReason

__all__ = [
    "Peak",
    "LoadPathWatch",
    "force_fraction_end",
    "stop_on_free_motion",
    "stop_without_convergence",
]


@dataclass(frozen=True, slots=True)
class Peak:
    """The largest stable force of a stage (N) and its load parameter."""

    force: float = 0.0
    load: float = 0.0

    def is_past(self, stage, lam: float) -> bool:
        """Whether load `lam` lies past the peak: ``post_peak_factor`` times its load."""
        return lam >= stage.post_peak_factor * self.load

    def said(self) -> str:
        return f"past the peak ({self.force:.4g} N at load {self.load:.4g})"


class LoadPathWatch:
    """The specimen's stiffness under the loading plate (N/m), the plate taken away
    (:func:`~beamparticle.lattice.load_path.load_path_stiffness`), kept while the state
    keeps its `key` (beams broken, cells released, contact points).

    Attributes
    ----------
    start : float or None
        The stiffness at the start of the stage (None: not measured, no plate).
    """

    def __init__(self, network, backend):
        self.network = network
        self.backend = backend
        self.start: float | None = None
        self._checked: tuple[tuple, float] | None = None

    def reset(self) -> None:
        """Forget the stiffness of the last stage."""
        self.start = self._checked = None

    def stiffness(self, key: tuple, prescribed: np.ndarray, plate_dofs: np.ndarray) -> float:
        """The stiffness under the plate of `plate_dofs` with `prescribed` DOFs held."""
        if self._checked is not None and self._checked[0] == key:
            return self._checked[1]
        stiffness = load_path_stiffness(self.network, prescribed, plate_dofs, self.backend)
        self._checked = (key, stiffness)
        return stiffness


def force_fraction_end(
    stage,
    peak: Peak,
    force: float,
    lam: float,
    *,
    broke: bool,
    path_start: float | None,
    plate_resists: Callable[[], bool],
    path_stiffness: Callable[[], float],
) -> str | None:
    """Whether the test is over by its force (N) at load `lam`: the stop detail, or None.

    `broke`: whether any beam broke; `path_start`: the load-path stiffness at the start
    of the stage (falsy: no plate, or nothing under it); `plate_resists()`: whether the
    plate bears on the specimen with a force rate above the fraction of the initial
    one; `path_stiffness()`: the load-path stiffness now (both asked for only when
    needed).
    """
    fraction = stage.stop_force_fraction
    if not (
        fraction
        and peak.force > 0
        and broke
        and force < fraction * peak.force
        and peak.is_past(stage, lam)
    ):
        return None
    said = (
        f"{peak.said()}, the force fell to {force:.4g} N, below {fraction:g} of the peak, "
        f"at load {lam:.4g}"
    )
    if not path_start:  # no plate (or nothing under it at the start)
        return said
    if plate_resists():
        return None  # the plate bears on a specimen that resists again
    stiffness = path_stiffness()
    if stiffness > fraction * path_start:
        return None  # the plate will bear on a specimen that still resists
    kept = stiffness / path_start
    return (
        f"{said}; under the loading plate the specimen kept {kept:.2g} of its stiffness "
        "there at the start: no load path is left"
    )


def stop_on_free_motion(
    stage, peak: Peak, last, *, broke_here: bool, error: Exception
) -> tuple[StopReason, str]:
    """The stop reason and its detail when a part too large to release moves freely.

    `last` is the last recorded event (None: none), `broke_here` whether the stage
    broke beams. Past the peak with the force already below its fraction, the test had
    ended by its force. A motion of the loading plate or of the specimen under it
    (:class:`NoLoadPathError`), in a loading test that broke beams, ends the test
    whatever its stop on the force: no load path is left. Any other mechanism (also one
    in the shrinkage or under the weight) ends it early.
    """
    ended = (
        stage.stop_force_fraction
        and last is not None
        and last.stage == stage.name
        and peak.force > 0
        and last.force < stage.stop_force_fraction * peak.force
        and peak.is_past(stage, last.load)
    )
    if ended:
        return StopReason.FORCE_FRACTION, (
            f"{peak.said()}, the force fell to {last.force:.4g} N, below "
            f"{stage.stop_force_fraction:g} of the peak, at load {last.load:.4g}; then {error}"
        )
    if (
        stage.eigen_rate == 0  # a loading test: not the shrinkage, nor the weight
        and stage.body_rate == 0
        and peak.force > 0
        and broke_here
        and isinstance(error, NoLoadPathError)
    ):
        return StopReason.NO_LOAD_PATH, f"{peak.said()}, {error}"
    return StopReason.MECHANISM, f"in stage {stage.name}: {error}"


def stop_without_convergence(
    stage,
    peak: Peak,
    *,
    broke_here: bool,
    path_start: float | None,
    path_stiffness: Callable[[], float],
    why: str,
) -> tuple[StopReason, str]:
    """The stop reason and its detail when the solver finds no next state (`why` says
    which: the contact states that found no consistent set).

    A loading test that stops on its force, that broke beams (`broke_here`) and had a
    peak, whose specimen under the loading plate, the plate taken away, has kept no
    more than ``stop_force_fraction`` of its stiffness there at the start of the stage
    (`path_start`; `path_stiffness()` now, asked for only then) has broken through: no
    load path is left, and the test is over (``no_load_path``, as
    :func:`force_fraction_end` would end it), whatever the contact states of its loose
    halves do. Any other run stops before its end, failed (``no_convergence``).
    """
    fraction = stage.stop_force_fraction
    if (
        fraction
        and stage.load_body is not None
        and stage.eigen_rate == 0  # a loading test: not the shrinkage, nor the weight
        and stage.body_rate == 0
        and path_start
        and peak.force > 0
        and broke_here
    ):
        stiffness = path_stiffness()
        if stiffness <= fraction * path_start:
            kept = stiffness / path_start
            return StopReason.NO_LOAD_PATH, (
                f"{peak.said()}, {why}; under the loading plate the specimen kept {kept:.2g} "
                "of its stiffness there at the start: no load path is left"
            )
    return StopReason.NO_CONVERGENCE, why
