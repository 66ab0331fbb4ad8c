"""VTU files of lattices open in meshio with the fields ParaView needs."""

import meshio
import numpy as np

from beamparticle.geometry.specimen import Specimen
from beamparticle.io.vtu import write_lattice_vtu
from beamparticle.lattice.model import build_lattice


def test_lattice_vtu_round_trip(tmp_path):
    lattice = build_lattice(
        Specimen(length=0.02, height=0.01, notch_depth=0.004),
        0.002,
        rng=np.random.default_rng(0),
        beam_modulus=1e10,
        inertia_factor=0.7,
    )
    u = np.random.default_rng(1).normal(size=lattice.n_dofs) * 1e-6
    strain = np.linspace(0, 1, lattice.n_beams)
    path = write_lattice_vtu(tmp_path / "l.vtu", lattice, u, beam_data={"strain": strain})
    mesh = meshio.read(path)
    polygons = sum(len(b.data) for b in mesh.cells if b.type == "polygon")
    lines = sum(len(b.data) for b in mesh.cells if b.type == "line")
    assert polygons == lattice.n_cells and lines == lattice.n_beams
    line_block = [k for k, b in enumerate(mesh.cells) if b.type == "line"][0]
    np.testing.assert_allclose(mesh.cell_data["strain"][line_block], strain)
    ids = np.concatenate(
        [
            d
            for d, b in zip(mesh.cell_data["cell_id"], mesh.cells, strict=True)
            if b.type == "polygon"
        ]
    )
    assert sorted(ids.astype(int)) == list(range(lattice.n_cells))
    # seeds (the line end points) carry the cell displacement
    seeds_u = mesh.point_data["displacement"][-lattice.n_cells :, :2]
    np.testing.assert_allclose(seeds_u, u.reshape(-1, 3)[:, :2])
