"""Three-point bending of a lattice beam, after an optional shrinkage stage.

Set-up: a beam ``length x height`` on two supports ``span`` apart, loaded at mid-span,
through rigid plates ``plate_width`` wide (:mod:`beamparticle.lattice.plates`) in
unilateral contact with the cells of the faces: they push and never pull, and the beam
may lift off. The plates are hinged by default (``plates = "hinged"``): each turns
about its centre, with a hinge spring so weak that it carries no moment to speak of
(:func:`~beamparticle.lattice.plates.hinge_stiffness`), so the plate follows the turn
of the beam's end and bears where the beam presses; a plate that touches the beam on
one side of its hinge only tips until it bears on the points that hold it.
``plates = "square"`` holds them square instead (they translate, and do not turn): a
square plate bears on its inner points when the beam's end turns, so that the reaction
moves by at most half the plate's width (5 mm of an 800 mm span) and, pushing only, it
cannot clamp the beam.
The beam is held horizontally by a pin: the core cell at mid-height above the left
support has its horizontal displacement held in the resting stage and the test (at
mid-height, so that the hold restrains no fibre of the beam in bending: the test is
statically determinate, with no arching). The supports are frictionless by default
(the right one a roller); ``support_friction`` gives the left one Coulomb friction,
which makes the horizontal hold redundant (friction alone could not hold the beam:
all its points may slip, or lift off, after an avalanche of breaks).
The stages follow the order of a laboratory test:

1. shrinkage (if an eigenstrain is given): the eigenstrain grows from 0 to its full
   value on the free specimen, held in a statically determinate way at two cells of
   its core (a pin and a roller at mid-height, above the supports, away from the
   drying faces), so beams break by drying alone;
2. the notch, if any, is cut at rest (``notch``): cells whose seeds lie in the notch
   are removed with their beams and contact points, beams crossing the notch are
   removed (the notch is sawn after drying, so drying cracks cannot form in it), and
   the beam re-equilibrates, held as in stage 1, with no plate attached; beams that
   break then are the stage's breaks;
3. the beam is laid on its supports (``resting``): the support plates are brought into
   contact with the deformed beam at zero force (bedded on it: every covered cell
   touches its plate) and its weight (``density``, kg/m^3, times standard gravity)
   grows from 0 to its full value; the supports then carry it, which also fixes the
   beam's position when the loading plate lets go of it (the weight makes the test
   determinate after an avalanche of breaks has unloaded the plate);
4. the bending test: the loading plate is brought into contact at zero force, and the
   test starts at zero force, displacement and crack opening, all measured from that
   state; the loading plate moves down (``displacement`` control) or the crack mouth
   opens (``crack_opening`` control, the default for notched beams, which follows the
   softening branch); the mid-span displacement is recorded either way, and the
   support reactions, which balance the load plus the weight.

With creep (``creep_coefficient`` phi > 0, the effective modulus method), the stresses
that shrinkage induces are those of the elastic solution divided by ``1 + phi``: the
failure thresholds are multiplied by ``1 + phi`` during the shrinkage stage (same
displacements: the free shrinkage of the cells stays whole) and every force is relaxed
by ``1 / (1 + phi)`` at the end of it, before the notch is cut and the test runs at
the instantaneous stiffness.

The lattice is built for the unnotched rectangle, so notched and unnotched cases with
the same seed share their mesh. With the notch cut after drying they share their
shrinkage stage too: given a :class:`StageCheckpoints` store, a run keeps the solver's
state at the end of that stage under the stage's
:meth:`~beamparticle.lattice.fracture.FractureSolver.fingerprint`, and a run with the
same fingerprint (the same mesh, laws, eigenstrains and stage) goes on from it instead
of computing it again, with the same results bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import shapely

from beamparticle.errors import InputError
from beamparticle.geometry.specimen import BendingLayout, Specimen, notch_polygon
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureOptions, FractureResult, FractureSolver, Stage
from beamparticle.lattice.laws import FailureLaw
from beamparticle.lattice.model import Lattice, cell_dofs, dof
from beamparticle.lattice.plates import RigidPlate, hinge_stiffness, place_plate, plate_contacts
from beamparticle.lattice.springs import Foundation
from beamparticle.stopping import StopReason

__all__ = [
    "LatticeBendingLoading",
    "LatticeBendingSetup",
    "lattice_bending_setup",
    "lattice_bending_stages",
    "run_lattice_bending",
    "StageCheckpoints",
    "CONTROLS",
    "PLATES",
    "PLATE_ROTATIONS",
]

#: the rigid bodies beyond the cells, in the order of their DOFs
PLATES = ("left support", "right support", "loading plate")
#: standard gravity (m/s^2)
GRAVITY = 9.80665

#: what the bending test prescribes: the load plate's displacement, or the crack mouth
#: opening (``auto``: the opening for a notched beam, the displacement otherwise)
CONTROLS = ("auto", "displacement", "crack_opening")
#: how the plates may turn: about a hinge at their centre, or not at all
PLATE_ROTATIONS = ("hinged", "square")


class StageCheckpoints(Protocol):
    """Where runs keep the solver's state at the end of a shared stage, by fingerprint."""

    def load(self, key: str) -> bytes | None:
        """The checkpoint stored under `key`, or None."""

    def save(self, key: str, checkpoint: bytes) -> None:
        """Store `checkpoint` under `key`."""


@dataclass(frozen=True)
class LatticeBendingLoading:
    """Control and limits of the bending test (m).

    ``control`` is one of :data:`CONTROLS`. The test ends at ``max_displacement`` of
    the load plate, at ``max_crack_opening`` (crack-opening control), or when the force
    falls below ``stop_force_fraction`` of its peak.
    """

    control: str = "auto"
    max_displacement: float = 6e-4
    max_crack_opening: float = 2e-3
    stop_force_fraction: float = 0.1

    def control_for(self, notched: bool) -> str:
        """Return the control actually used: ``auto`` resolved for a notched or plain beam."""
        if self.control != "auto":
            return self.control
        return "crack_opening" if notched else "displacement"


@dataclass(frozen=True)
class LatticeBendingSetup:
    """Plates, holds and notch of a three-point bending lattice model.

    ``plates`` are the left support, the right support and the loading plate (rigid
    bodies of three DOFs each after the cells', :meth:`plate_dof`); ``pin`` and
    ``roller`` the core cells holding the beam at rest (the pin also holds it
    horizontally in the resting stage and the test); ``notch_cells`` and
    ``notch_beams`` what the notch cuts; ``mouth_cells`` the bottom cells on each side
    of the notch, whose relative horizontal displacement is the crack mouth opening;
    ``hinged`` whether the plates turn about their centres (else they are held square).
    """

    lattice: Lattice
    plates: tuple[RigidPlate, RigidPlate, RigidPlate]
    pin: int
    roller: int
    notch_cells: np.ndarray
    notch_beams: np.ndarray
    mouth_cells: tuple[int, int] | None
    density: float = 0.0
    hinged: bool = True

    @property
    def n_dofs(self) -> int:
        return self.lattice.n_dofs + 3 * len(self.plates)

    @property
    def cell_weight(self) -> np.ndarray:
        """(n,) weight of each cell (N): ``density g area thickness``, none for the notch."""
        weight = self.density * GRAVITY * self.lattice.cell_area * self.lattice.thickness
        weight = weight.copy()
        weight[self.notch_cells] = 0.0
        return weight

    @property
    def weight(self) -> float:
        """Weight of the specimen (N), the notch cut away."""
        return float(self.cell_weight.sum())

    def body_force(self) -> np.ndarray:
        """(N,) the weight of the cells on their uy DOFs (N, downwards)."""
        force = np.zeros(self.n_dofs)
        force[dof(np.arange(self.lattice.n_cells), "uy")] = -self.cell_weight
        return force

    def held_in_test(self) -> np.ndarray:
        """DOFs held in the resting stage and the test besides the plates' ``uy``: the
        ``ux`` of each plate, its ``theta`` if it is held square, and the ``ux`` of the
        pin."""
        components = ("ux",) if self.hinged else ("ux", "theta")
        plates = [self.plate_dof(p, c) for p in range(len(self.plates)) for c in components]
        return np.r_[plates, dof([self.pin], "ux")]

    def hinges(self) -> Foundation | None:
        """The hinge springs on the plates' ``theta`` (N m/rad), None for square plates."""
        if not self.hinged:
            return None
        dofs = [self.plate_dof(p, "theta") for p in range(len(self.plates))]
        stiffness = [hinge_stiffness(self.lattice, plate) for plate in self.plates]
        return Foundation(np.array(dofs), np.array(stiffness))

    def plate_dof(self, plate: int, component: str = "uy") -> int:
        """DOF of plate 0 (left support), 1 (right support), 2 (load): ux, uy or theta."""
        return self.lattice.n_dofs + 3 * plate + {"ux": 0, "uy": 1, "theta": 2}[component]


def _nearest_core_cell(lattice: Lattice, x: float) -> int:
    """The cell whose seed is nearest to ``(x, mid-height)``."""
    xmin, ymin, xmax, ymax = lattice.specimen.bounds
    target = np.array([x, 0.5 * (ymin + ymax)])
    return int(np.argmin(np.linalg.norm(lattice.positions - target, axis=1)))


def lattice_bending_setup(
    lattice: Lattice,
    specimen: Specimen,
    layout: BendingLayout,
    *,
    support_friction: float = 0.0,
    density: float = 0.0,
    plates: str = "hinged",
) -> LatticeBendingSetup:
    """Return the plates, holds and notch cut of three-point bending of `lattice`.

    `support_friction` is the Coulomb coefficient of the left support (0: none; the
    beam is held horizontally by a pin at the core cell above it); `density` (kg/m^3)
    gives the beam its weight; `plates` is one of :data:`PLATE_ROTATIONS`.
    """
    if plates not in PLATE_ROTATIONS:
        raise InputError(
            f"expected one of {', '.join(PLATE_ROTATIONS)}, got {plates!r}",
            key="bending.plates",
        )
    if not support_friction >= 0:
        raise InputError(
            f"expected a friction coefficient >= 0, got {support_friction}",
            key="contact.support_friction",
        )
    middle = specimen.length / 2
    left, right = middle - layout.span / 2, middle + layout.span / 2
    width = layout.plate_width
    bodies = (
        place_plate(lattice, PLATES[0], "bottom", left, width, friction=support_friction),
        place_plate(lattice, PLATES[1], "bottom", right, width),
        place_plate(lattice, PLATES[2], "top", middle, width),
    )
    notch_cells = np.zeros(0, dtype=np.int64)
    notch_beams = np.zeros(0, dtype=np.int64)
    mouth = None
    notch = notch_polygon(specimen)
    if notch is not None:
        inside = shapely.contains_xy(notch, *lattice.positions.T)
        notch_cells = np.flatnonzero(inside)
        segments = shapely.linestrings(lattice.positions[lattice.beam_cells])
        crossing = shapely.intersects(segments, notch)
        notch_beams = np.flatnonzero(crossing | inside[lattice.beam_cells].any(axis=1))
        bottom = np.setdiff1d(lattice.face_cells("bottom"), notch_cells)
        x = lattice.positions[bottom, 0]
        centre = specimen.notch_centre
        if not (np.any(x < centre) and np.any(x > centre)):
            raise InputError("no cells on both sides of the notch", key="specimen.notch_position")
        mouth = (
            int(bottom[x < centre][np.argmax(x[x < centre])]),
            int(bottom[x > centre][np.argmin(x[x > centre])]),
        )
        if notch_beams.size == 0:
            raise InputError(
                "the notch cuts no beam: make it deeper or wider than a cell",
                key="specimen.notch_depth",
            )
        for plate in bodies:
            if np.isin(plate.cells, notch_cells).any():
                raise InputError(
                    f"the notch cuts cells under the {plate.name}", key="specimen.notch_position"
                )
    return LatticeBendingSetup(
        lattice,
        bodies,
        _nearest_core_cell(lattice, left),
        _nearest_core_cell(lattice, right),
        notch_cells,
        notch_beams,
        mouth,
        float(density),
        hinged=plates == "hinged",
    )


def lattice_bending_stages(
    setup: LatticeBendingSetup,
    loading: LatticeBendingLoading,
    *,
    shrinkage: bool,
    notch_before: bool = False,
    creep_coefficient: float = 0.0,
) -> list[Stage]:
    """Return the loading stages: shrinkage (optional), the notch cut (if any), bending.

    `notch_before` cuts the notch at the start of the shrinkage stage (a notch sawn
    before drying, which then dries its flanks too). `creep_coefficient` phi relaxes the
    shrinkage stresses by ``1 / (1 + phi)`` (see the module docstring).
    """
    N = setup.n_dofs
    plate_dofs = np.arange(setup.lattice.n_dofs, N)
    notch_dofs = cell_dofs(setup.notch_cells)
    notched = setup.notch_beams.size > 0
    cut_first = shrinkage and notch_before and notched
    at_rest = np.r_[
        dof([setup.pin], "ux"), dof([setup.pin], "uy"), dof([setup.roller], "uy"), plate_dofs
    ]
    relax = 1.0 / (1.0 + creep_coefficient) if shrinkage and creep_coefficient > 0 else None
    stages = []
    if shrinkage:
        stages.append(
            Stage(
                "shrinkage",
                np.r_[at_rest, notch_dofs] if cut_first else at_rest,
                0.0,
                eigen_rate=1.0,
                end=1.0,
                remove_beams=setup.notch_beams if cut_first else None,
                remove_cells=setup.notch_cells if cut_first else None,
                threshold_factor=1.0 + creep_coefficient,
            )
        )
    if notched and not cut_first:
        stages.append(
            Stage(
                "notch",
                np.r_[at_rest, notch_dofs],
                0.0,
                end=0.0,
                remove_beams=setup.notch_beams,
                remove_cells=setup.notch_cells,
                relax=relax,
            )
        )
        relax = None
    load_v = setup.plate_dof(2)
    supports_v = [setup.plate_dof(0), setup.plate_dof(1)]

    # the plates' ux (and theta if they are square), and the pin: the core cell above
    # the left support held horizontally, so that the beam keeps its place whatever its
    # contacts with the supports do (all of them may slip, or lift off, after an
    # avalanche of breaks)
    fixed = np.r_[setup.held_in_test(), supports_v, notch_dofs]
    reaction = np.zeros(N)
    reaction[supports_v] = 1.0  # the upward reactions of the supports
    contacts = plate_contacts(
        setup.lattice, list(setup.plates), setup.lattice.n_dofs, first_id=2 * setup.lattice.n_beams
    )
    on_supports = np.isin(contacts.dofs[:, 3:], plate_dofs[:6]).any(axis=1)
    stages.append(
        Stage(
            "resting",
            np.r_[fixed, load_v],
            0.0,
            body_rate=1.0,
            end=1.0,
            force_measure=reaction,
            reaction_measure=reaction,
            contacts=contacts.subset(on_supports),
            relax=relax,
        )
    )
    measure = np.zeros(N)
    measure[load_v] = -1.0  # downward mid-span displacement
    control = loading.control_for(setup.mouth_cells is not None)
    common = dict(
        displacement_measure=measure,
        reaction_measure=reaction,
        contacts=contacts.subset(~on_supports),
        stop_force_fraction=loading.stop_force_fraction,
        load_body=2,
    )
    if control == "displacement":
        stages.append(
            Stage(
                "bending",
                np.r_[fixed, load_v],
                np.r_[np.zeros(len(fixed)), -1.0],
                end=loading.max_displacement,
                force_measure=measure,
                end_reason=StopReason.MAX_DISPLACEMENT,
                **common,
            )
        )
    else:
        left, right = setup.mouth_cells
        opening = np.zeros(N)
        opening[dof(right, "ux")] = 1.0
        opening[dof(left, "ux")] = -1.0
        pattern = np.zeros(N)
        pattern[load_v] = -1.0  # the load pushes the plate down
        stages.append(
            Stage(
                "bending",
                fixed,
                0.0,
                end=loading.max_crack_opening,
                force_pattern=pattern,
                control=opening,
                max_displacement=loading.max_displacement,
                end_reason=StopReason.MAX_CRACK_OPENING,
                **common,
            )
        )
    return stages


def run_lattice_bending(
    lattice: Lattice,
    specimen: Specimen,
    layout: BendingLayout,
    loading: LatticeBendingLoading,
    criterion: FailureCriterion,
    law: ContactLaw,
    *,
    beam_eigenstrain=None,
    notch_before: bool = False,
    creep_coefficient: float = 0.0,
    support_friction: float = 0.0,
    density: float = 0.0,
    plates: str = "hinged",
    failure_law: FailureLaw | None = None,
    options: FractureOptions | None = None,
    progress=None,
    observer=None,
    checkpoints: StageCheckpoints | None = None,
) -> tuple[FractureResult, LatticeBendingSetup]:
    """Run the shrinkage stage (if `beam_eigenstrain` is given), the notch cut and the test.

    `beam_eigenstrain` (m,) is the shrinkage strain of each beam
    (:func:`beamparticle.coupling.shrinkage.beam_eigenstrain` of the strain at the
    seeds); `notch_before` cuts the notch before the shrinkage instead of after it;
    `creep_coefficient` (phi >= 0) relaxes the shrinkage stresses (effective modulus);
    `support_friction` is the Coulomb coefficient of the left support (0: none);
    `density` (kg/m^3) the beam's, for its weight on the supports (0: weightless);
    `plates` ``"hinged"`` or ``"square"`` (:data:`PLATE_ROTATIONS`); `failure_law` what
    a beam at its criterion does (:mod:`beamparticle.lattice.laws`; None: brittle);
    `checkpoints` a store of shrinkage
    stages shared by runs (see the module docstring; None: the run computes its own).
    """
    setup = lattice_bending_setup(
        lattice,
        specimen,
        layout,
        support_friction=support_friction,
        density=density,
        plates=plates,
    )
    solver = FractureSolver(
        lattice,
        criterion,
        law,
        extra_bodies=PLATES,
        beam_eigenstrain=beam_eigenstrain,
        body_force=setup.body_force(),
        foundation=setup.hinges(),
        failure_law=failure_law,
        options=options,
        progress=progress,
        observer=observer,
    )
    stages = lattice_bending_stages(
        setup,
        loading,
        shrinkage=beam_eigenstrain is not None,
        notch_before=notch_before,
        creep_coefficient=creep_coefficient,
    )
    if checkpoints is None or beam_eigenstrain is None:
        return solver.run(stages), setup
    shared = stages[:1]  # the shrinkage stage
    key = solver.fingerprint(shared)
    stored = checkpoints.load(key)
    if stored is not None:
        solver.resume(stored)
        return solver.run(stages), setup

    def keep(stage: Stage) -> None:
        if stage is shared[0]:
            checkpoints.save(key, solver.checkpoint())

    return solver.run(stages, after_stage=keep), setup
