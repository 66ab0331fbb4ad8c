"""Drying edges of a surface cracking test: the skin's shrinkage varies in the plane
(:class:`beamparticle.coupling.skin.InPlaneSkinShrinkage`), the lattice follows it in
stages of patterns (:func:`beamparticle.lattice.skin.pattern_loading`), and the skin
cracks where the hydric gradient of the borders is."""

import json

import numpy as np
import pytest

from beamparticle.coupling.skin import (
    InPlaneSkinShrinkage,
    SkinProfiles,
    SkinShrinkage,
    skin_shrinkage_history,
    skin_shrinkage_profiles,
)
from beamparticle.drying import DryingConfig, simulate_drying
from beamparticle.geometry.specimen import Specimen
from beamparticle.io.tables import read_csv
from beamparticle.lattice.skin import pattern_loading
from beamparticle.study import load_study, run_study

DAY = 86400.0
SKIN = 0.005
DEPTH = 0.1


def test_the_in_plane_field_adds_each_drying_edge_excess_to_the_face():
    times = np.array([0.0, 10.0])
    face = SkinShrinkage(times, np.array([0.0, -4e-4]), np.array([0.0, -1e-4]))
    positions = np.array([0.0, 0.01, 0.1])
    across_x = SkinProfiles(
        times,
        positions,
        skin=np.array([[0.0, 0.0, 0.0], [-1e-3, -6e-4, -4e-4]]),
        substrate=np.array([[0.0, 0.0, 0.0], [-9e-4, -3e-4, -1.5e-4]]),
        far_position=0.1,
    )
    across_y = SkinProfiles(
        times,
        positions,
        skin=np.array([[0.0, 0.0, 0.0], [-8e-4, -5e-4, -4e-4]]),
        substrate=np.array([[0.0, 0.0, 0.0], [-5e-4, -2e-4, -1e-4]]),
        far_position=0.1,
    )
    only_x = InPlaneSkinShrinkage(face, across_x)
    both = InPlaneSkinShrinkage(face, across_x, across_y)
    points = np.array([[0.0, 0.1], [0.1, 0.1], [0.01, 0.0], [0.005, 0.1]])
    # one direction: the section's skin against its far substrate, -1e-3 + 1.5e-4
    assert only_x.at(points, 10.0) == pytest.approx([-8.5e-4, -2.5e-4, -4.5e-4, -6.5e-4])
    # far from both: the face alone; the far substrate of x is 0.5e-4 below the face's
    assert both.at(points[1:2], 10.0) == pytest.approx([-3e-4 + 0.5e-4])
    # a corner: both excesses (x: -6e-4 + 4e-4 + 0.5e-4, y: -8e-4 + 4e-4 - 0)
    corner = both.at(np.array([[0.01, 0.0]]), 10.0)
    assert corner == pytest.approx([-3e-4 - 1.5e-4 - 4e-4])
    assert both.at(points, 5.0) == pytest.approx(0.5 * both.at(points, 10.0))
    positions_x, along = only_x.along("across_x", 10.0)
    assert np.array_equal(positions_x, positions)
    assert along == pytest.approx(only_x.at(np.column_stack([positions, positions]), 10.0))


def test_a_stage_changes_no_beam_eigenstrain_by_more_than_its_step():
    rng = np.random.default_rng(0)
    phase = rng.uniform(0, 1, 50)

    def eigenstrain(t):  # beams whose strains grow at their own pace, one turns back
        values = -1e-4 * (1 - np.exp(-t / (0.2 + phase)))
        values[0] = -1e-4 * np.sin(np.pi * t)
        return values

    times = np.linspace(0, 1, 201)
    loading = pattern_loading(times, eigenstrain, [0.25, 1.0], step=0.1)
    largest = max(np.abs(eigenstrain(t)).max() for t in times)
    steps = np.abs(np.diff(loading.eigenstrain, axis=0)).max(axis=1)
    one_sample = np.abs(np.diff([eigenstrain(t) for t in times], axis=0)).max()
    assert np.all(steps <= 0.1 * largest + one_sample)
    assert len(loading.names) >= 8 and 0.25 in loading.times and loading.times[-1] == 1.0
    assert loading.eigenstrain_after(loading.output_stages[1.0], 50) == pytest.approx(
        eigenstrain(1.0)
    )
    assert loading.time_of(loading.names[1], 0.5) == pytest.approx(
        0.5 * (loading.times[1] + loading.times[2])
    )
    stages = loading.stages(np.zeros(0, dtype=np.int64))
    total = sum(stage.eigenstrain * stage.end * stage.eigen_rate for stage in stages)
    assert total == pytest.approx(eigenstrain(1.0), abs=1e-18)


def test_the_section_across_a_drying_edge_joins_the_face_drying_away_from_it():
    """The 2D drying of a section through the depth, drying through its face and one side:
    at the side the skin is at the ambient humidity through its depth; a day later, 40 mm
    away, it dries as the face alone does."""
    config = DryingConfig(
        drying_faces=["top", "left"], duration=DAY, shrinkage_coefficient=4e-3,
        surface_element_size=2e-4, element_size=1e-2,
    )  # fmt: skip
    section = simulate_drying(Specimen(0.04, DEPTH, 1.0), config)
    alone = simulate_drying(
        Specimen(0.01, DEPTH, 1.0), config.model_copy(update={"drying_faces": ["top"]})
    )
    face = skin_shrinkage_history(alone, [DAY], skin_depth=SKIN, face_y=DEPTH, x=0.005)
    profiles = skin_shrinkage_profiles(
        section, [DAY], skin_depth=SKIN, face_y=DEPTH, positions=section.mesh.x,
        far_position=0.04,
    )  # fmt: skip
    at_ambient = 4e-3 * (config.ambient_relative_humidity - config.initial_relative_humidity)
    assert profiles.skin[0, 0] == pytest.approx(at_ambient, rel=1e-9)
    assert profiles.skin[0, -1] == pytest.approx(face.skin[0], rel=0.01)
    assert profiles.far_substrate_at(DAY) == pytest.approx(face.substrate[0], rel=0.01)
    assert np.all(np.diff(profiles.skin[0]) >= -1e-12)  # the skin less dry away from the edge


def _surface_run(tmp_path, name, edges):
    study = tmp_path / f"{name}.toml"
    study.write_text(
        'study = "surface_cracking"\nseed = 0\n'
        f"[surface]\nwidth = 0.03\nheight = 0.03\ndrying_edges = {json.dumps(edges)}\n"
        "[drying]\nshrinkage_coefficient = 4e-3\nduration = 1209600.0\n"
        "surface_element_size = 2e-4\nelement_size = 1e-2\n"
        "[output]\nanalyze = 'final'\nks_samples = 0\n"
    )
    out = tmp_path / name
    results = run_study(load_study(study), out).summary["results"]
    return results, read_csv(out / "crack_openings.csv")


def test_a_drying_edge_cracks_the_skin_along_it(tmp_path):
    """The face and the left edge dry: the skin cracks more within 5 mm of the left edge
    than of the right one, and more than it does there when the face dries alone."""
    face_only, cracks_face = _surface_run(tmp_path, "face", [])
    edge, cracks_edge = _surface_run(tmp_path, "edge", ["left"])
    band = 0.005

    def lengths(cracks):
        x = cracks["x_m"]
        return cracks["length_m"][x < band].sum(), cracks["length_m"][x > 0.03 - band].sum()

    left_face, right_face = lengths(cracks_face)
    left_edge, right_edge = lengths(cracks_edge)
    assert left_edge > 1.5 * right_edge
    assert left_edge > 1.5 * left_face
    assert 0.5 < left_face / right_face < 2.0  # the face alone: no side preferred
    assert edge["n_stages"] > face_only["n_stages"]  # the patterns need more stages
    assert edge["largest_relative_strain"] < face_only["largest_relative_strain"] < 0
    assert edge["energy_balance_error"] < 1e-9
    assert (tmp_path / "edge" / "skin_shrinkage_across_x.csv").is_file()
    assert not (tmp_path / "edge" / "skin_shrinkage_across_y.csv").exists()
