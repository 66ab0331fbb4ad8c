"""The spring network of the fracture solver: the no-bridge test of a beam."""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.springs import SpringNetwork
from tests.fracture_helpers import small_lattice


def test_a_beam_in_an_intact_triangle_is_no_bridge():
    """`in_intact_triangle` (which lets a downdate skip its definiteness check) never
    holds for a beam whose removal splits the graph of intact beams."""
    lattice = small_lattice(length=0.012, height=0.008, cell_size=0.001, seed=3)
    network = SpringNetwork(lattice, ContactLaw(0.3), lattice.n_dofs)
    cells = lattice.beam_cells

    def components():
        keep = network.intact
        graph = sp.coo_matrix(
            (np.ones(keep.sum()), (cells[keep, 0], cells[keep, 1])),
            shape=(lattice.n_cells, lattice.n_cells),
        )
        return connected_components(graph, directed=False)[0]

    seen = {True: 0, False: 0}
    for beam in np.random.default_rng(5).permutation(lattice.n_beams)[: 2 * lattice.n_beams // 3]:
        before = components()
        triangle = network.in_intact_triangle(int(beam))
        network.remove_beams([beam], contact=False)
        seen[triangle] += 1
        if triangle:
            assert components() == before
    assert seen[True] and seen[False]
