"""Three-point bending of a beam in the continuum model: mesh, node sets, plates, stages.

:class:`ContinuumBendingSetup`, as in the lattice study: supports at ``+-span/2``
about mid-length and the load at mid-span, each through a rigid plate of width
``plate_width``; the plates are rollers (no friction) and the horizontal rigid motion
is removed by ``u_x(a) = -u_x(b)`` for the two top nodes at the edges of the centre
column, which keeps a symmetric problem symmetric. The beam rests on two point supports
while it shrinks (:func:`resting_dofmap`), on the support plates while its weight is
laid on them (:func:`supports_dofmap`), and on the plates while it is bent
(:func:`loading_dofmap`, :func:`bending_stage`); :func:`support_reactions` gives what
the supports carry. The run is in :mod:`.bending`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from beamparticle.continuum.equilibrium import LinearControl
from beamparticle.continuum.fem import Discretisation, DofMap
from beamparticle.continuum.linear import lu_factor
from beamparticle.continuum.mazars import MaterialState, MazarsLaw, equivalent_strain
from beamparticle.continuum.mesh import MeshSizes, SpecimenMesh, specimen_mesh
from beamparticle.continuum.newton import fill_reducing
from beamparticle.continuum.problem import StageProblem
from beamparticle.continuum.regularisation import LocalSoftening, Regularisation
from beamparticle.geometry.specimen import BendingLayout, Specimen

__all__ = [
    "ContinuumBendingSetup",
    "continuum_bending_setup",
    "resting_dofmap",
    "supports_dofmap",
    "loading_dofmap",
    "support_reactions",
    "ordered_stage",
    "bending_stage",
    "first_damage_force",
    "weakened_centre",
]


@dataclass(frozen=True, eq=False)
class ContinuumBendingSetup:
    """Mesh, discretisation and the node sets of the three-point bending test.

    ``support_plates``: the nodes under each support plate; ``support_points``: the
    node at each support centre; ``load_plate``: the nodes under the loading plate;
    ``symmetric_pair``: top nodes with ``u_x(a) = -u_x(b)``; ``opening_pair``: bottom
    nodes whose relative horizontal displacement is the crack opening (the gauge).
    """

    specimen_mesh: SpecimenMesh
    discretisation: Discretisation
    bending: BendingLayout
    support_plates: tuple[np.ndarray, np.ndarray]
    support_points: tuple[int, int]
    load_plate: np.ndarray
    symmetric_pair: tuple[int, int]
    opening_pair: tuple[int, int]

    @property
    def specimen(self) -> Specimen:
        return self.specimen_mesh.specimen

    @property
    def notch(self) -> np.ndarray:
        return self.specimen_mesh.notch


def continuum_bending_setup(
    specimen: Specimen,
    bending: BendingLayout,
    sizes: MeshSizes | None = None,
    *,
    gauge_length: float | None = None,
) -> ContinuumBendingSetup:
    """Return the mesh and node sets of three-point bending of `specimen`.

    The crack opening is the relative horizontal displacement of two bottom nodes
    `gauge_length` apart about the crack; by default the notch mouth (the CMOD), or
    without a notch the refined zone (at least the beam height), so that a crack
    anywhere in it opens the gauge.
    """
    sizes = sizes or MeshSizes()
    centre = specimen.length / 2
    supports = (centre - bending.span / 2, centre + bending.span / 2)
    half_plate = bending.plate_width / 2
    marks = [centre - half_plate, centre + half_plate]
    for x in supports:
        marks += [x - half_plate, x, x + half_plate]
    mesh = specimen_mesh(specimen, sizes, load_position=centre, breakpoints=marks)
    discretisation = Discretisation(mesh.mesh, specimen.thickness)
    left, right = mesh.centre_column
    return ContinuumBendingSetup(
        specimen_mesh=mesh,
        discretisation=discretisation,
        bending=bending,
        support_plates=tuple(
            mesh.nodes_where(x=x, y=0.0, half_width=half_plate) for x in supports
        ),
        support_points=tuple(mesh.node_at(x, 0.0) for x in supports),
        load_plate=mesh.nodes_where(x=centre, y=specimen.height, half_width=half_plate),
        symmetric_pair=(mesh.node_at(left, specimen.height), mesh.node_at(right, specimen.height)),
        opening_pair=_gauge(
            mesh,
            specimen,
            gauge_length or max(sizes.refined_width, specimen.height),
            notch_mouth=gauge_length is None and specimen.has_notch,
        ),
    )


def _gauge(mesh: SpecimenMesh, specimen: Specimen, length: float, *, notch_mouth: bool):
    left, right = mesh.centre_column
    if notch_mouth:
        return mesh.node_at(left, 0.0), mesh.node_at(right, 0.0)
    half = min(length / 2, 0.5 * specimen.length - 1e-9)
    crack = (left + right) / 2
    return mesh.node_at(crack - half, 0.0), mesh.node_at(crack + half, 0.0)


def _orphan_dofs(discretisation: Discretisation, active: np.ndarray) -> np.ndarray:
    """Return the dofs of nodes that belong to no active element (a cut notch)."""
    used = np.zeros(discretisation.n_dofs, dtype=bool)
    used[discretisation.element_dofs[active].ravel()] = True
    return np.flatnonzero(~used)


def _symmetric_pair(setup: ContinuumBendingSetup):
    a, b = setup.symmetric_pair
    return ([2 * a, 2 * b], [1.0, -1.0])


def resting_dofmap(setup: ContinuumBendingSetup, active: np.ndarray) -> DofMap:
    """Return the statically determinate supports of a beam at rest (no plates)."""
    fixed = [2 * node + 1 for node in setup.support_points]
    return DofMap.build(
        setup.discretisation.n_dofs,
        fixed=np.concatenate([fixed, _orphan_dofs(setup.discretisation, active)]),
        groups=[_symmetric_pair(setup)],
    )


def _plates(setup: ContinuumBendingSetup, active: np.ndarray, *, loading_plate: bool) -> DofMap:
    """Return the support plates, and the loading plate if asked (see :func:`loading_dofmap`)."""
    x = setup.discretisation.mesh.p[0]
    groups = [_symmetric_pair(setup)]
    if loading_plate:
        groups.append((2 * setup.load_plate + 1, 1.0))
    for plate, centre in zip(setup.support_plates, setup.support_points, strict=True):
        groups.append((2 * plate + 1, x[plate] - x[centre]))
    return DofMap.build(
        setup.discretisation.n_dofs,
        fixed=_orphan_dofs(setup.discretisation, active),
        groups=groups,
    )


def supports_dofmap(setup: ContinuumBendingSetup, active: np.ndarray) -> DofMap:
    """Return the support plates of the bending stage without the loading plate.

    The beam lies on its supports (its weight laid on them) before the loading plate is
    placed; the plates are those of :func:`loading_dofmap`.
    """
    return _plates(setup, active, loading_plate=False)


def loading_dofmap(setup: ContinuumBendingSetup, active: np.ndarray) -> DofMap:
    """Return the plates of the bending stage.

    Each support plate is rigid and rotates freely about its centre (a roller under a
    hinge): ``u_y = (x - x_s) theta``; the loading plate translates: its ``u_y`` are
    tied to one unknown. The plates are bilateral ties: under the weight and the load
    the support reactions push (the tests check that they stay positive).
    """
    return _plates(setup, active, loading_plate=True)


def support_reactions(
    setup: ContinuumBendingSetup, stage: StageProblem, stress: np.ndarray, factor: float = 1.0
) -> tuple[float, float]:
    """Return the upward forces (N) of the left and right supports on the beam.

    Each is the sum, over the nodes of its plate, of the internal forces of `stress`
    (e, q, 3) minus the external forces of `stage` at the load factor (the weight).
    """
    discretisation = setup.discretisation
    unbalanced = discretisation.internal_force(stress, stage.active) - stage.external_force(factor)
    left, right = (float(unbalanced[2 * plate + 1].sum()) for plate in setup.support_plates)
    return left, right


def ordered_stage(setup, law, dofmap, active, **stage_options) -> StageProblem:
    """Return the stage with its unknowns in a fill-reducing order."""
    probe = StageProblem(
        setup.discretisation, law, dofmap, np.zeros(setup.discretisation.n_dofs), active
    )
    virgin = MaterialState.virgin(setup.discretisation.weights.shape, law)
    ordered = fill_reducing(dofmap, probe.elastic_matrix(virgin))
    return StageProblem(setup.discretisation, law, ordered, active=active, **stage_options)


def _unit_vector(size: int, index: int, value: float = 1.0) -> np.ndarray:
    vector = np.zeros(size)
    vector[index] = value
    return vector


def bending_stage(
    setup: ContinuumBendingSetup,
    law: MazarsLaw,
    *,
    base: np.ndarray | None = None,
    state: MaterialState | None = None,
    eigenstrain=0.0,
    creep_strain=0.0,
    weight=None,
    regularisation: Regularisation | None = None,
    max_damage: float = 0.999999,
) -> tuple[StageProblem, LinearControl, LinearControl]:
    """Return the bending stage and its two controls ``(stage, displacement, opening)``.

    The stage starts from the full displacement `base` with the history `state` (the
    end of a shrinkage, or nothing), the constant `eigenstrain` and `creep_strain`, and
    the nodal forces `weight` (n_dofs,), constant (None: weightless); its unknown force
    ``F > 0`` pushes the loading plate down. ``displacement`` is the plate's downward
    displacement, ``opening`` the crack opening (both from `base`).
    """
    discretisation = setup.discretisation
    base = np.zeros(discretisation.n_dofs) if base is None else base
    state = state or MaterialState.virgin(discretisation.weights.shape, law)
    active = ~setup.notch
    dofmap = loading_dofmap(setup, active)
    probe = StageProblem(discretisation, law, dofmap, base, active)
    dofmap = fill_reducing(dofmap, probe.elastic_matrix(state))
    plate = dofmap.unknown_of(2 * int(setup.load_plate[0]) + 1)
    # F > 0 pushes the plate down: the external force on the plate unknown is -F.
    load_pattern = _unit_vector(dofmap.size, plate, -1.0)
    displacement = LinearControl(_unit_vector(dofmap.size, plate, -1.0), "displacement")
    left, right = setup.opening_pair
    opening_vector = np.zeros(dofmap.size)
    for node, sign in ((right, 1.0), (left, -1.0)):
        opening_vector[dofmap.unknown_of(2 * node)] += sign * dofmap.coefficient[2 * node]
    stage = StageProblem(
        discretisation,
        law,
        dofmap,
        base,
        active,
        regularisation=regularisation or LocalSoftening(),
        eigenstrain_start=eigenstrain,
        eigenstrain_end=eigenstrain,
        force_start=0.0 if weight is None else weight,
        force_end=0.0 if weight is None else weight,
        load_pattern=load_pattern,
        max_damage=max_damage,
        creep_strain=creep_strain,
    )
    return stage, displacement, LinearControl(opening_vector, "crack_opening")


def first_damage_force(stage: StageProblem, state: MaterialState, unit=None) -> float:
    """Return the plate force (N) at which an undamaged point would reach ``kappa_0``.

    From the elastic response `unit` to a unit force with the secant stiffness of
    `state` (computed if not given); it sizes the load steps (the shrinkage strains are
    left out of this estimate).
    """
    if unit is None:
        unit = lu_factor(stage.elastic_matrix(state)).solve(stage.load_pattern)
    unit_strain = stage.discretisation.strain(stage.dofmap.expand(unit))
    largest = equivalent_strain(unit_strain, stage.law.poisson_ratio)[stage.active].max()
    return stage.law.damage_threshold / largest


def weakened_centre(setup: ContinuumBendingSetup, law: MazarsLaw, damage: float) -> MaterialState:
    """Return the starting history: undamaged, but for the centre column of an unnotched beam.

    An unnotched beam of uniform material on a symmetric mesh damages over a wide zone
    at the bottom before its peak; where that diffuse damage must localise into one
    crack band, the equilibrium path bifurcates, the tangent is singular in the modes
    that localise elsewhere and Newton fails (at 2 mm elements, on the reference
    beam). Starting the centre column (one element wide, at mid-span) at `damage`
    (its stiffness ``(1 - damage)`` times the rest's) is the imperfection that places
    the crack there, as a notch does; a notched beam starts undamaged.
    """
    state = MaterialState.virgin(setup.discretisation.weights.shape, law)
    if not damage > 0 or setup.specimen_mesh.specimen.has_notch:
        return state
    left, right = setup.specimen_mesh.centre_column
    x = setup.discretisation.corners.mean(axis=1)[:, 0]
    column = (x > left) & (x < right)
    initial = state.damage.copy()
    initial[column] = damage
    return replace(state, damage=initial)
