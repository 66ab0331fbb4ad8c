"""Saw-tooth softening beams at the scale of specimens: the energy a crack dissipates over
its projected area, and the notched reference beam's peak and work of fracture against
the cell size (G_F = 100 N/m, 10 teeth). Slow (10 s to 3 min each): run by hand with
``pytest -m slow``.

Three of the properties asked of the law do not hold yet; their tests are marked as
expected failures (strict: they fail the suite as soon as they pass, so that the mark is
taken off; any error but a failed assertion fails them too), with what was measured.
docs/lattice.md explains where the extra energy goes: a crack of tortuosity 1.2 that
branches, the shear and bending of the beams removed, and the softening beside the
crack.
"""

from pathlib import Path

import numpy as np
import pytest

from beamparticle.study import load_study, parse_study, run_study

EXAMPLES = Path(__file__).parents[2] / "examples"
SAWTOOTH = {"law": "sawtooth", "fracture_energy": 100.0, "teeth": 10}

pytestmark = pytest.mark.slow


def run(tmp_path, example, **sections):
    """The results of `example` with `sections` updated (``seed`` among them)."""
    data = load_study(EXAMPLES / example).model_dump()
    data["seed"] = sections.pop("seed", data["seed"])
    for section, values in sections.items():
        data[section].update(values)
    if "output" in data:  # the tables only, without the pictures and VTU files
        data["output"] = {**(data["output"] or {}), "files": "tables"}
    config = parse_study({k: v for k, v in data.items() if v is not None}, source=example)
    return run_study(config, tmp_path / "run").summary["results"]


@pytest.fixture(scope="module")
def tension(tmp_path_factory):
    """Uniaxial tension, 100 x 50 mm, 2 mm cells, pulled to 1 % of its peak."""
    return run(
        tmp_path_factory.mktemp("tension"),
        "uniaxial_tension.toml",
        seed=3,
        lattice={"cell_size": 0.002},
        failure=SAWTOOTH,
        loading={"max_displacement": 5e-4, "stop_force_fraction": 0.01},
    )


def test_a_tension_crack_dissipates_at_least_gf_times_its_broken_facets(tension):
    """Each beam removed has dissipated G_F times its facet (its envelope is scaled so),
    more with bending and shear, and beams that only soften dissipate more: the energy
    over G_F times the section is at least what the broken facets add up to over the
    section, which a crack through the section makes at least 1. The energy is that of
    the removed beams and that of the others. (Measured: 2.35 = 1.80 + 0.55, facets
    1.51.)"""
    assert tension["crack_height_coverage"] > 0.9
    assert tension["crack_facets_over_section"] >= 1.0
    assert tension["dissipation_in_crack_over_gf_section"] >= tension["crack_facets_over_section"]
    assert tension["dissipation_over_gf_section"] == pytest.approx(
        tension["dissipation_in_crack_over_gf_section"]
        + tension["dissipation_beside_crack_over_gf_section"],
        rel=1e-9,
    )


def test_a_tension_crack_has_a_tortuosity_between_1_and_1_5(tension):
    """The crack's broken facets over their projection on the section (measured 1.22;
    facets of random directions would give pi / 2)."""
    assert 1.0 <= tension["crack_tortuosity"] <= 1.5
    assert tension["crack_projected_over_section"] >= 0.95


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="measured 2.35, while the crack's tortuosity is 1.22: it branches (its facets "
    "project to 1.24 sections), its removed beams give up 1.80 (G_F times their facets, "
    "1.51, and the energy of their shear and bending modes) and the beams beside it 0.55 "
    "(docs/lattice.md)",
)
def test_a_tension_crack_dissipates_gf_times_a_tortuosity_between_1_and_1_5(tension):
    factor = tension["dissipation_over_gf_section"]
    assert 1.0 <= factor <= 1.5, f"{factor:.3g} (tortuosity {tension['crack_tortuosity']:.3g})"


CELLS = (0.004, 0.003, 0.002)
SEEDS = (1, 2, 3)


@pytest.fixture(scope="module")
def notched(tmp_path_factory):
    """The notched reference beam (50 mm notch) at 4, 3 and 2 mm cells, 3 seeds each:
    (peak N, work of fracture J/m^2) per run, by cell size."""
    found = {}
    for cell in CELLS:
        for seed in SEEDS:
            results = run(
                tmp_path_factory.mktemp(f"notched-{cell}-{seed}"),
                "notched_bending.toml",
                seed=seed,
                lattice={"cell_size": cell},
                failure=SAWTOOTH,
                loading={"max_displacement": 3e-3, "stop_force_fraction": 0.05},
            )
            found.setdefault(cell, []).append(
                (results["peak_force_N"], results["work_of_fracture_J_per_m2"])
            )
    return {cell: np.array(rows) for cell, rows in found.items()}


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="measured 1366 / 1453 / 1446 N at 4 / 3 / 2 mm: 6.4 % apart",
)
def test_the_notched_peak_is_within_6_percent_at_2_3_and_4_mm_cells(notched):
    means = np.array([notched[cell][:, 0].mean() for cell in CELLS])
    assert means.max() / means.min() - 1.0 <= 0.06, f"mean peaks {means.round(1)} N"


@pytest.mark.xfail(
    strict=True, raises=AssertionError, reason="measured 1.3 to 2.7 times G_F (129-266 J/m^2)"
)
def test_the_notched_work_of_fracture_is_within_20_percent_of_gf(notched):
    work = np.concatenate([notched[cell][:, 1] for cell in CELLS])
    ratio = work / SAWTOOTH["fracture_energy"]
    assert np.all(np.abs(ratio - 1.0) <= 0.2), f"work of fracture / G_F {ratio.round(2)}"
