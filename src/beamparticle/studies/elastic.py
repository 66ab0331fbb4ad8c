"""Study ``lattice_elastic``: the elastic constants of a random lattice by virtual tests.

A specimen (default 0.1 x 0.1 m) is pulled along x and along y; the study reports the
Young's modulus and Poisson ratio (means over the two directions) and the anisotropy
``|E_x - E_y| / mean(E)``. Beam properties are calibrated from ``[material]`` unless
``[lattice] beam_modulus`` and ``inertia_factor`` are given.

A ``[failure]`` section (that of a fracture study, say) is the criterion the tests are
checked against: the summary then gives the largest failure index of the beams in each
test (``max_failure_index_x``, ``_y``; below 1, no beam of the lattice would have broken
at the test's strain, so the constants are those of the lattice as it is loaded). Its
law must be ``"brittle"``: the tests are linear, so a law that softens beams would be
ignored (refused, naming ``failure.law``).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field, model_validator

from beamparticle.config import (
    FailureConfig,
    LatticeConfig,
    MaterialConfig,
    Section,
    SolverConfig,
    SpecimenConfig,
    StudyConfig,
    check_failure_law,
)
from beamparticle.io import write_csv
from beamparticle.io.lattice_figures import plot_deformed, plot_mesh
from beamparticle.io.vtu import write_lattice_vtu
from beamparticle.lattice.assembly import beam_response
from beamparticle.lattice.homogenization import uniaxial_elastic_test
from beamparticle.studies.common import (
    criterion_from_config,
    failure_law_from_config,
    lattice_for_study,
    quick_cells,
)
from beamparticle.studies.sizes import lattice_size
from beamparticle.study import Study

__all__ = ["ElasticStudyConfig", "STUDY", "run"]

#: the failure laws the study uses (its tests are linear), and why no other
FAILURE_LAWS = ("brittle",)
WHY = "its tests are linear, no beam breaks or softens in them"


class ElasticTestConfig(Section):
    """Imposed nominal strain of the virtual uniaxial tests."""

    strain: float = Field(1e-4, gt=0, lt=0.1, description="nominal axial strain")


class ElasticStudyConfig(StudyConfig):
    specimen: SpecimenConfig = Field(
        default_factory=lambda: SpecimenConfig(length=0.1, height=0.1, thickness=0.1)
    )
    lattice: LatticeConfig = Field(default_factory=LatticeConfig)
    material: MaterialConfig = Field(default_factory=MaterialConfig)
    test: ElasticTestConfig = Field(default_factory=ElasticTestConfig)
    failure: FailureConfig | None = None
    solver: SolverConfig = Field(default_factory=SolverConfig)

    unused_keys: ClassVar[dict[str, str]] = {
        "material.density": "the elastic tests do not weigh the specimen"
    }

    @model_validator(mode="after")
    def _law_used(self) -> ElasticStudyConfig:
        if self.failure is not None:
            check_failure_law(self.failure, study=self.study, usable=FAILURE_LAWS, why=WHY)
        return self


def run(config: ElasticStudyConfig, run_dir, *, progress) -> dict:
    """Build the lattice, test it along x and y, write tables, VTU and figures."""
    cell_size = config.lattice.cell_size
    task = progress.start("lattice_elastic", total=4)
    rng = np.random.default_rng(config.seed)
    lattice, properties = lattice_for_study(
        config.specimen.to_specimen(), config.lattice, config.material, rng=rng
    )
    beams = None  # the beams' failure law, if the tests are checked against it
    if config.failure is not None:
        criterion = criterion_from_config(config.failure, lattice.n_beams, rng=rng)
        law = failure_law_from_config(
            config.failure, study=config.study, usable=FAILURE_LAWS, why=WHY
        )
        beams = law.on(lattice, criterion)
    task.advance(cells=lattice.n_cells)
    tests = []
    for axis in "xy":
        test = uniaxial_elastic_test(
            lattice, axis, strain=config.test.strain, backend=config.solver.backend
        )
        tests.append(test)
        response = beam_response(lattice, test.solution.displacement)
        write_lattice_vtu(
            run_dir.path(f"tension_{axis}.vtu"),
            lattice,
            test.solution.displacement,
            beam_data={
                "axial_force_N": response.axial_force,
                "strain": response.strain,
                "rotation_rad": response.rotation,
            },
        )
        plot_deformed(
            lattice,
            test.solution.displacement,
            run_dir.path(f"deformed_{axis}.png"),
            amplification=0.1 / config.test.strain,
            cell_values=test.solution.displacement.reshape(-1, 3)[:, "xy".index(axis)],
            value_label=f"u{axis} (m)",
            title=f"uniaxial test along {axis} (displacements x{0.1 / config.test.strain:g})",
        )
        task.advance(E=test.young_modulus, nu=test.poisson_ratio)
    xmin, ymin, xmax, ymax = lattice.specimen.bounds
    zoom = min(xmax - xmin, ymax - ymin, 20 * cell_size)
    plot_mesh(lattice, run_dir.path("mesh.png"), window=(xmin, ymin, xmin + zoom, ymin + zoom))
    write_csv(
        run_dir.path("elastic_tests.csv"),
        {
            "axis": np.array([t.axis for t in tests]),
            "young_modulus_Pa": np.array([t.young_modulus for t in tests]),
            "poisson_ratio": np.array([t.poisson_ratio for t in tests]),
            "axial_strain": np.array([t.axial_strain for t in tests]),
            "lateral_strain": np.array([t.lateral_strain for t in tests]),
            "stress_Pa": np.array([t.stress for t in tests]),
        },
    )
    task.advance()
    task.close()
    moduli = np.array([t.young_modulus for t in tests])
    young = moduli.mean()
    poisson = np.mean([t.poisson_ratio for t in tests])
    checked = {}
    if beams is not None:  # the largest failure index of the beams in each test
        for test in tests:
            deformation = lattice.mode_operator @ test.solution.displacement
            index = float(beams.failure_index(deformation).max())
            checked[f"max_failure_index_{test.axis}"] = index
    return {
        "young_modulus": young,
        "poisson_ratio": poisson,
        "anisotropy": abs(moduli[0] - moduli[1]) / young,
        "young_modulus_x": moduli[0],
        "young_modulus_y": moduli[1],
        "poisson_ratio_x": tests[0].poisson_ratio,
        "poisson_ratio_y": tests[1].poisson_ratio,
        "young_modulus_error": young / config.material.young_modulus - 1,
        "poisson_ratio_error": poisson - config.material.poisson_ratio,
        "beam_modulus": properties.beam_modulus,
        "inertia_factor": properties.inertia_factor,
        "cell_size": cell_size,
        "n_cells": lattice.n_cells,
        "n_beams": lattice.n_beams,
        "tessellation": lattice.report,
        **checked,
    }


STUDY = Study(
    "lattice_elastic",
    ElasticStudyConfig,
    run,
    "Young's modulus and Poisson ratio of a random lattice by virtual tests",
    quick=quick_cells,
    size=lattice_size,
)
