"""A drying skin on its substrate: the plan view of a surface cracking test.

The lattice is the plan view of the skin of a drying face: its out-of-plane
``thickness`` is the skin depth ``h`` (m), so a beam's section is ``h`` times its
facet. What lies beneath holds the skin through a shear-lag foundation: each cell is
tied to the (fixed) substrate by two in-plane springs, on ``ux`` and ``uy``, of
stiffness ``k A_i`` (N/m), ``A_i`` the cell's area (m^2) and ``k`` the foundation
stiffness per unit area (N/m^3, a shear stress per unit of slip):

    k = G_s / h,    G_s = E_s / (2 (1 + nu_s))

the shear of a substrate layer as deep as the skin carrying the slip between skin and
substrate (:func:`shear_lag_stiffness`). The shear-lag length of the foundation is
``l_s = sqrt(E h / k)`` with ``E`` the skin's modulus (:func:`shear_lag_length`);
within about ``l_s`` of a free edge or a crack the skin relaxes. At a straight free
edge (``x = 0``, ``u_y = 0`` along it) ``E / (1 - nu^2) h u'' = k u`` with no normal
stress at the edge gives ``u_x = -(1 + nu) eps_sh l_1 exp(-x / l_1)``,
``l_1 = sqrt(E h / ((1 - nu^2) k))`` (the lattice follows it: the tests).

Far from the edges a bonded skin under a uniform shrinkage ``eps_sh < 0`` does not
move: the eigenstrain forces on a cell of the Voronoi mesh sum to
``E_b h eps_sh sum_f L_f n_f = 0`` (its facets form a closed polygon, each beam being
normal to its facet), and act along the beam axes (no moment). Every beam there has
the mechanical strain ``-eps_sh`` and no rotation, so its failure index is
``(-eps_sh / eps_cr)^p`` and the first break comes at ``-eps_sh = eps_cr`` (the
weakest threshold when the thresholds scatter): :func:`far_field_onset`. The
far-field stress is then equibiaxial, ``sigma = E_b (-eps_sh)`` (the Love-Weber mean
of the beam forces: the kites ``L_f l / 2`` of the beams tile the area), which is
``E / (1 - nu) (-eps_sh)`` of the homogenised lattice.

A skin with ``restraint = "free"`` has no foundation; free edges are then held at one
cell (its three DOFs: statically determinate), so that a uniform shrinkage contracts
it without any stress. Held edges (a wall cast on a slab, a lift on the lift below)
hold the three DOFs of the cells touching them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureOptions, FractureResult, FractureSolver, Stage
from beamparticle.lattice.laws import FailureLaw
from beamparticle.lattice.model import Lattice, cell_dofs
from beamparticle.lattice.springs import Foundation

__all__ = [
    "EDGES",
    "SkinRestraint",
    "shear_lag_stiffness",
    "shear_lag_length",
    "skin_foundation",
    "held_dofs",
    "far_field_onset",
    "skin_stages",
    "SkinLoading",
    "skin_loading",
    "PatternLoading",
    "pattern_loading",
    "PATTERN_STEP",
    "run_skin",
    "shrink_skin",
]

#: a stage of a shrinkage that is not proportional in space changes no beam's
#: eigenstrain by more than this fraction of the largest eigenstrain of the history
PATTERN_STEP = 1.0 / 16.0

#: the edges of the patch that can be held
EDGES = ("left", "right", "bottom", "top")


@dataclass(frozen=True)
class SkinRestraint:
    """How the skin is held: ``stiffness`` the foundation stiffness per unit area k
    (N/m^3; 0 for a free skin) and the ``held_edges`` (names of :data:`EDGES`)."""

    stiffness: float = 0.0
    held_edges: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.stiffness >= 0:
            raise ValueError(f"the foundation stiffness must be >= 0, got {self.stiffness}")
        unknown = set(self.held_edges) - set(EDGES)
        if unknown:
            raise ValueError(f"unknown edges {sorted(unknown)}: expected some of {EDGES}")

    @property
    def bonded(self) -> bool:
        return self.stiffness > 0


def shear_lag_stiffness(
    substrate_modulus: float, substrate_poisson_ratio: float, skin_depth: float
) -> float:
    """Return ``k = G_s / h`` (N/m^3), ``G_s = E_s / (2 (1 + nu_s))``.

    >>> round(shear_lag_stiffness(30e9, 0.2, 0.005) / 1e12, 3)
    2.5
    """
    shear_modulus = substrate_modulus / (2.0 * (1.0 + substrate_poisson_ratio))
    return shear_modulus / skin_depth


def shear_lag_length(skin_modulus: float, skin_depth: float, stiffness: float) -> float:
    """Return the shear-lag length ``sqrt(E h / k)`` (m) of a skin on its foundation.

    >>> round(shear_lag_length(30e9, 0.005, 2.5e12), 5)
    0.00775
    """
    return float(np.sqrt(skin_modulus * skin_depth / stiffness))


def skin_foundation(lattice: Lattice, stiffness: float) -> Foundation:
    """Return the foundation tying every cell's ``ux`` and ``uy`` with ``k A_i`` (N/m)."""
    cells = np.arange(lattice.n_cells)
    dofs = np.column_stack([3 * cells, 3 * cells + 1]).ravel()
    return Foundation(dofs, np.repeat(stiffness * lattice.cell_area, 2))


def held_dofs(lattice: Lattice, restraint: SkinRestraint) -> np.ndarray:
    """Return the DOFs held by `restraint`: the three DOFs of the cells on its held
    edges; for a free skin with free edges, those of the cell nearest the centre (a
    statically determinate hold)."""
    cells = [lattice.face_cells(edge) for edge in restraint.held_edges]
    if not cells and not restraint.bonded:
        centre = 0.5 * (lattice.positions.min(axis=0) + lattice.positions.max(axis=0))
        cells = [[int(np.argmin(np.linalg.norm(lattice.positions - centre, axis=1)))]]
    if not cells:
        return np.zeros(0, dtype=np.int64)
    return cell_dofs(np.unique(np.concatenate(cells)).astype(np.int64))


def far_field_onset(criterion: FailureCriterion, beams=None) -> float:
    """Return the shrinkage magnitude ``-eps_sh`` at which the first far-field beam of a
    bonded skin breaks: the smallest critical strain of `beams` (default all)."""
    critical = np.atleast_1d(np.asarray(criterion.critical_strain, dtype=float))
    if beams is not None and critical.size > 1:
        critical = critical[beams]
    return float(critical.min())


def skin_stages(
    held: np.ndarray, increments: Sequence[float], names: Sequence[str]
) -> list[Stage]:
    """Return one shrinkage stage per increment of the eigenstrain multiplier.

    Stage ``k`` changes the multiplier by ``increments[k]`` (a negative increment: the
    skin swells back, as when the substrate catches up with it; zero: a stage at rest)
    with the `held` DOFs fixed; the stages in a row follow the multiplier from 0 to
    ``sum(increments)``.
    """
    held = np.asarray(held, dtype=np.int64)
    return [
        Stage(name, prescribed=held, eigen_rate=float(np.sign(step)), end=abs(float(step)))
        for name, step in zip(names, increments, strict=True)
    ]


@dataclass(frozen=True)
class SkinLoading:
    """A shrinkage history cut into monotone stages.

    ``reference`` the eigenstrain at multiplier 1 (the largest magnitude of the
    history); per stage: its ``names``, the multiplier ``increments``, and its start and
    end times ``starts``, ``ends`` (s); ``samples`` the (times, multipliers) of the
    history, for mapping a stage's load back to time; ``output_stages`` the stage that
    ends at each output time.
    """

    reference: float
    names: tuple[str, ...]
    increments: np.ndarray
    starts: np.ndarray
    ends: np.ndarray
    samples: tuple[np.ndarray, np.ndarray]
    output_stages: dict[float, str]

    def stages(self, held: np.ndarray) -> list[Stage]:
        """The stages of the history with the `held` DOFs fixed (:func:`skin_stages`)."""
        return skin_stages(held, self.increments, self.names)

    def initial_eigenstrain(self, n_beams: int) -> np.ndarray:
        """The beams' eigenstrain per unit multiplier: :attr:`reference` everywhere."""
        return np.full(n_beams, self.reference)

    def eigenstrain_after(self, stage: str, n_beams: int) -> np.ndarray:
        """The beams' eigenstrain (n_beams,) at the end of `stage`."""
        k = self.names.index(stage)
        return np.full(n_beams, float(np.cumsum(self.increments)[k]) * self.reference)

    @property
    def largest_strain(self) -> float:
        """The eigenstrain of largest magnitude of the history (signed)."""
        return self.reference

    def time_of(self, stage: str, load: float) -> float:
        """The time (s) at load parameter `load` of `stage` (linear in the history)."""
        k = self.names.index(stage)
        times, eta = self.samples
        inside = (times >= self.starts[k]) & (times <= self.ends[k])
        t, e = times[inside], eta[inside]
        start = float(np.sum(self.increments[:k]))
        target = start + np.sign(self.increments[k]) * load
        if self.increments[k] == 0 or t.size < 2:
            return float(self.ends[k])
        order = np.argsort(e)
        return float(np.interp(target, e[order], t[order]))


def skin_loading(times, strain, output_times) -> SkinLoading:
    """Cut the history `strain` (k,) at `times` (s, from the start of drying; a first
    sample at ``t = 0`` of zero strain is assumed when missing) into stages: one
    between consecutive output times, split further where the strain turns back.

    >>> loading = skin_loading([0, 1, 2, 3], [0, -2e-4, -4e-4, -3e-4], [2, 3])
    >>> loading.reference, loading.names, [round(float(d), 12) for d in loading.increments]
    (-0.0004, ('drying_1', 'drying_2'), [1.0, -0.25])
    >>> round(loading.time_of("drying_1", 0.25), 6), loading.output_stages
    (0.5, {2.0: 'drying_1', 3.0: 'drying_2'})
    """
    times = np.asarray(times, dtype=float)
    strain = np.asarray(strain, dtype=float)
    if times[0] > 0:
        times, strain = np.r_[0.0, times], np.r_[0.0, strain]
    reference = float(strain[np.argmax(np.abs(strain))])
    if reference == 0:
        reference = -1.0  # no shrinkage at all: any reference, the multiplier stays 0
    eta = strain / reference
    outputs = np.asarray(sorted(float(t) for t in output_times))
    # the history's turning points, then the output times
    slope = np.sign(np.diff(eta))
    turns = times[1:-1][(slope[1:] * slope[:-1]) < 0]
    cuts = np.unique(np.r_[turns[turns < outputs[-1]], outputs])
    starts = np.r_[0.0, cuts[:-1]]
    at = np.interp(np.r_[0.0, cuts], times, eta)
    names = tuple(f"drying_{k + 1}" for k in range(len(cuts)))
    output_stages = {float(t): names[int(np.searchsorted(cuts, t))] for t in outputs}
    return SkinLoading(reference, names, np.diff(at), starts, cuts, (times, eta), output_stages)


@dataclass(frozen=True)
class PatternLoading:
    """A shrinkage history that is not proportional in space, cut into stages.

    ``times`` (k + 1,) the cut times from 0 (s) and ``eigenstrain`` (k + 1, m) the beams'
    eigenstrain at them; stage ``k`` (named ``names[k]``) takes every beam's
    eigenstrain linearly from row ``k`` to row ``k + 1`` as its load parameter goes
    from 0 to 1, with the time linear in it too; ``output_stages`` the stage that
    ends at each output time.
    """

    names: tuple[str, ...]
    times: np.ndarray
    eigenstrain: np.ndarray
    output_stages: dict[float, str]

    def stages(self, held: np.ndarray) -> list[Stage]:
        """One stage per interval, each with the change of the pattern over it
        (``Stage.eigenstrain``), with the `held` DOFs fixed."""
        held = np.asarray(held, dtype=np.int64)
        steps = np.diff(self.eigenstrain, axis=0)
        return [
            Stage(name, prescribed=held, eigen_rate=1.0, end=1.0, eigenstrain=step)
            for name, step in zip(self.names, steps, strict=True)
        ]

    def initial_eigenstrain(self, n_beams: int) -> np.ndarray:
        """The pattern of the first stage (each stage sets its own)."""
        return self.eigenstrain[1] - self.eigenstrain[0]

    def eigenstrain_after(self, stage: str, n_beams: int) -> np.ndarray:
        return self.eigenstrain[self.names.index(stage) + 1]

    @property
    def largest_strain(self) -> float:
        flat = self.eigenstrain.ravel()
        return float(flat[np.argmax(np.abs(flat))]) if flat.size else 0.0

    def time_of(self, stage: str, load: float) -> float:
        k = self.names.index(stage)
        return float(self.times[k] + load * (self.times[k + 1] - self.times[k]))


def pattern_loading(times, eigenstrain_at, output_times, *, step: float = PATTERN_STEP):
    """Cut a history of beam eigenstrains into stages (:class:`PatternLoading`).

    `eigenstrain_at(t)` returns the (m,) eigenstrain at time `t` (s; zero at 0); the
    candidate cuts are the sample `times` (s) and the `output_times`, up to the last
    output time. A stage ends at each output time, and earlier where going on to the
    next candidate would change some beam's eigenstrain over the stage by more than
    `step` times the largest magnitude of the whole history (an interval between two
    candidates is never split).

    >>> ramp = lambda t: np.array([-1e-4 * t, -2e-4 * t * t])  # two beams, t in days
    >>> loading = pattern_loading(np.linspace(0, 1, 11), ramp, [0.5, 1.0], step=0.25)
    >>> loading.names, [round(float(t), 2) for t in loading.times]
    (('drying_1', 'drying_2', 'drying_3', 'drying_4', 'drying_5'), [0.0, 0.5, 0.7, 0.8, 0.9, 1.0])
    >>> loading.output_stages
    {0.5: 'drying_1', 1.0: 'drying_5'}
    """
    outputs = np.asarray(sorted(float(t) for t in output_times))
    samples = np.asarray(times, dtype=float)
    candidates = np.unique(np.r_[samples[(samples > 0) & (samples < outputs[-1])], outputs])
    # two passes over the candidates (the largest first) keep two patterns in memory
    largest = max(float(np.abs(eigenstrain_at(t)).max(initial=0.0)) for t in candidates)
    bound = step * largest
    is_output = np.isin(candidates, outputs)
    cut_times, cut_values = [0.0], []
    previous = None  # the pattern at the candidate before
    for k, t in enumerate(candidates):
        value = np.asarray(eigenstrain_at(t), dtype=float)
        if not cut_values:
            cut_values.append(np.zeros_like(value))  # zero at t = 0
        ends_before = k and cut_times[-1] < candidates[k - 1]
        if ends_before and np.abs(value - cut_values[-1]).max() > bound:  # ends before t
            cut_times.append(float(candidates[k - 1]))
            cut_values.append(previous)
        if is_output[k]:
            cut_times.append(float(t))
            cut_values.append(value)
        previous = value
    names = tuple(f"drying_{k + 1}" for k in range(len(cut_times) - 1))
    ends = np.asarray(cut_times[1:])
    output_stages = {float(t): names[int(np.searchsorted(ends, t))] for t in outputs}
    return PatternLoading(names, np.asarray(cut_times), np.stack(cut_values), output_stages)


def run_skin(
    lattice: Lattice,
    criterion: FailureCriterion,
    law: ContactLaw,
    restraint: SkinRestraint,
    beam_eigenstrain: np.ndarray,
    *,
    increments: Sequence[float] = (1.0,),
    names: Sequence[str] | None = None,
    failure_law: FailureLaw | None = None,
    options: FractureOptions | None = None,
    progress=None,
    observer=None,
) -> FractureResult:
    """Shrink the skin: the eigenstrain ``eta beam_eigenstrain`` with ``eta`` from 0 to
    ``sum(increments)``, one stage per increment (named `names`, default
    ``shrinkage_1 ...``), on the foundation and held edges of `restraint`; its beams
    follow `failure_law` (:mod:`beamparticle.lattice.laws`; None: brittle)."""
    names = names or [f"shrinkage_{k + 1}" for k in range(len(increments))]
    stages = skin_stages(held_dofs(lattice, restraint), increments, names)
    solver = _skin_solver(
        lattice,
        criterion,
        law,
        restraint,
        beam_eigenstrain,
        failure_law=failure_law,
        options=options,
        progress=progress,
        observer=observer,
    )
    return solver.run(stages)


def shrink_skin(
    lattice: Lattice,
    criterion: FailureCriterion,
    law: ContactLaw,
    restraint: SkinRestraint,
    loading: SkinLoading | PatternLoading,
    *,
    failure_law: FailureLaw | None = None,
    options: FractureOptions | None = None,
    progress=None,
    observer=None,
) -> FractureResult:
    """Shrink the skin along the stages of `loading`, on the foundation and held edges
    of `restraint`; its beams follow `failure_law` (None: brittle)."""
    eigenstrain = loading.initial_eigenstrain(lattice.n_beams)
    solver = _skin_solver(
        lattice,
        criterion,
        law,
        restraint,
        eigenstrain,
        failure_law=failure_law,
        options=options,
        progress=progress,
        observer=observer,
    )
    return solver.run(loading.stages(held_dofs(lattice, restraint)))


def _skin_solver(lattice, criterion, law, restraint, eigenstrain, **settings) -> FractureSolver:
    """The solver of the skin; `settings` are the solver's keyword arguments (the
    failure law, options, progress and observer)."""
    foundation = skin_foundation(lattice, restraint.stiffness) if restraint.bonded else None
    return FractureSolver(
        lattice, criterion, law, beam_eigenstrain=eigenstrain, foundation=foundation, **settings
    )
