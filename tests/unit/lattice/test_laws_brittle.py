"""The brittle law: one beam pulled until it breaks, once, at its criterion."""

import numpy as np
import pytest

from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.laws import REMOVAL, BrittleLaw
from tests.fracture_helpers import pulled_beam, square_grid_lattice

EPS_CR, THETA_CR = 1.2e-4, 2e-3


def test_one_beam_breaks_once_at_its_criterion_and_gives_up_its_energy():
    lattice, result = pulled_beam(BrittleLaw())
    assert list(result.kind[result.kind != "contact"]) == ["start", "break", "settled", "end"]
    assert not result.intact[0]
    broke = np.flatnonzero(result.kind == "break")[0]
    # at the criterion: the strain term alone reaches 1 (no rotation), the force f_t A
    assert result.beam_strain[broke] == pytest.approx(EPS_CR, rel=1e-12)
    assert result.strain_term[broke] == pytest.approx(1.0, rel=1e-12)
    assert result.rotation_term[broke] == pytest.approx(0.0, abs=1e-12)
    assert result.stable[broke]
    f_t_area = lattice.beam_modulus * EPS_CR * float(lattice.beam_area[0])
    assert result.force[broke] == pytest.approx(f_t_area, rel=1e-12)
    # the beam gives up its elastic energy, half its force times its elongation, and
    # nothing is released at a tooth
    energy = 0.5 * f_t_area * EPS_CR * float(lattice.beam_length[0])
    assert result.beam_dissipated_energy == pytest.approx(energy, rel=1e-9)
    assert result.released_energy[-1] == pytest.approx(energy, rel=1e-9)
    assert result.softening_released_energy == 0.0
    # broken, the beam carries nothing: the force is zero to the end
    assert np.all(np.abs(result.force[broke + 1 :]) < 1e-9 * f_t_area)
    assert result.energy_balance_error < 1e-9


def test_the_brittle_law_is_the_default():
    _, default = pulled_beam()
    _, brittle = pulled_beam(BrittleLaw())
    for name in ("kind", "load", "force", "beam_strain", "released_energy"):
        np.testing.assert_array_equal(getattr(default, name), getattr(brittle, name))


def test_brittle_beams_scale_their_thresholds_with_the_stage_and_are_removed():
    lattice = square_grid_lattice(3, 2, 0.002)
    criterion = FailureCriterion(np.full(lattice.n_beams, EPS_CR), THETA_CR)
    beams = BrittleLaw().on(lattice, criterion)
    beams.start_stage(2.0)  # creep: 1 + phi
    np.testing.assert_array_equal(beams.criterion.critical_strain, 2.0 * EPS_CR)
    beams.start_stage(1.0)
    assert beams.criterion is criterion
    assert beams.next_event(0) == REMOVAL and REMOVAL.kind == "break"
    assert beams.state() is None and BrittleLaw().summary(None, None) == {}
    # the index of a beam stretched to its threshold along its axis is 1
    deformation = np.zeros(3 * lattice.n_beams)
    deformation[0::3] = EPS_CR * lattice.beam_length
    np.testing.assert_allclose(beams.failure_index(deformation), 1.0, rtol=1e-12)
