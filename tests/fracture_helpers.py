"""Small fracture set-ups shared by the tests."""

import numpy as np
import shapely

from beamparticle.geometry.specimen import Specimen
from beamparticle.geometry.tessellation import tessellate
from beamparticle.lattice.calibration import calibrate
from beamparticle.lattice.model import Lattice, build_lattice
from beamparticle.lattice.tension import tension_stage as library_tension_stage

PROPS = calibrate(34e9, 0.2)


def small_lattice(length=0.02, height=0.01, cell_size=0.001, seed=0, notch_depth=0.0):
    specimen = Specimen(length=length, height=height, thickness=0.1, notch_depth=notch_depth)
    return build_lattice(
        specimen,
        cell_size,
        rng=np.random.default_rng(seed),
        beam_modulus=PROPS.beam_modulus,
        inertia_factor=PROPS.inertia_factor,
    )


def skin_lattice(size=0.04, seed=1, depth=0.002, young=34e9, poisson=0.2):
    """The plan view of a square patch of skin `depth` deep, 1 mm cells."""
    properties = calibrate(young, poisson)
    return build_lattice(
        Specimen(size, size, depth),
        0.001,
        rng=np.random.default_rng(seed),
        beam_modulus=properties.beam_modulus,
        inertia_factor=properties.inertia_factor,
    )


def tension_stage(lattice, end, *, rate_sign=1.0, name="tension", stop=None):
    """The uniaxial tension stage of the library (:mod:`beamparticle.lattice.tension`)."""
    return library_tension_stage(
        lattice, end, rate_sign=rate_sign, name=name, stop_force_fraction=stop
    )


def tension_dofs(lattice):
    """Prescribed DOFs, unit rates, force weights and displacement measure of tension."""
    stage = library_tension_stage(lattice, 1.0)
    return stage.prescribed, stage.prescribed_rate, stage.force_measure, stage.displacement_measure


def square_grid_lattice(nx, ny, pitch):
    """A lattice of square cells: `nx` by `ny` seeds on a grid of `pitch` (m)."""
    x, y = np.meshgrid((np.arange(nx) + 0.5) * pitch, (np.arange(ny) + 0.5) * pitch)
    seeds = np.column_stack([x.ravel(), y.ravel()])
    tessellation = tessellate(seeds, shapely.box(0, 0, nx * pitch, ny * pitch), cell_size=pitch)
    return Lattice.from_tessellation(
        tessellation,
        thickness=0.1,
        beam_modulus=PROPS.beam_modulus,
        inertia_factor=PROPS.inertia_factor,
    )


def pulled_beam(failure_law=None, *, stretch=3.0, eps_cr=1.2e-4, theta_cr=2e-3):
    """Two square cells and their beam, pulled along its axis to `stretch` times its
    threshold strain `eps_cr` (the far cell free to turn, on a soft spring), under
    `failure_law` (None: the solver's default). Returns the lattice and the result."""
    from beamparticle.lattice.contact import ContactLaw
    from beamparticle.lattice.failure import FailureCriterion
    from beamparticle.lattice.fracture import FractureSolver
    from beamparticle.lattice.model import dof
    from beamparticle.lattice.springs import Foundation
    from beamparticle.lattice.stages import Stage

    lattice = square_grid_lattice(2, 1, 0.002)
    end = stretch * eps_cr * float(lattice.beam_length[0])
    prescribed = np.r_[dof([0], "ux"), dof([0, 1], "uy"), dof([0], "theta"), dof([1], "ux")]
    measure = np.zeros(lattice.n_dofs)
    measure[dof([1], "ux")] = 1.0
    stage = Stage(
        "tension",
        prescribed,
        np.r_[0.0, 0.0, 0.0, 0.0, 1.0],
        end=end,
        displacement_measure=measure,
        force_measure=measure,
    )
    solver = FractureSolver(
        lattice,
        FailureCriterion(eps_cr, theta_cr),
        ContactLaw(0.3, normal_stiffness_factor=1e-12, tangential_stiffness_factor=1e-12),
        foundation=Foundation(dof([1], "theta"), 1e-6),
        failure_law=failure_law,
    )
    return lattice, solver.run([stage])
