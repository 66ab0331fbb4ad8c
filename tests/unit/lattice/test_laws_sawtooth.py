"""The saw-tooth law: the teeth, the per-beam state, and one beam pulled to failure
through its teeth."""

import numpy as np
import pytest

from beamparticle.errors import InputError
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureSolver
from beamparticle.lattice.laws import REMOVAL, SawtoothLaw
from beamparticle.lattice.model import dof
from beamparticle.lattice.springs import Foundation
from beamparticle.lattice.stages import Stage
from tests.fracture_helpers import square_grid_lattice

EPS_CR, THETA_CR, G_F = 1.2e-4, 2e-3, 100.0


def test_teeth_start_intact_and_step_down_the_envelope():
    teeth = SawtoothLaw(G_F, teeth=10).teeth_of(30e9, [0.001, 0.002, 0.004], EPS_CR)
    x, r = teeth.threshold_ratio, teeth.stiffness_ratio
    np.testing.assert_array_equal(r[:, 0], 1.0)
    np.testing.assert_array_equal(x[:, 0], 1.0)
    assert np.all(np.diff(x, axis=1) > 0) and np.all(np.diff(r, axis=1) < 0)
    # every tooth on the linear envelope: r_k x_k = sigma / f_t = (x_u - x_k) / (x_u - 1)
    x_u = teeth.ultimate_strain_ratio[:, None]
    np.testing.assert_allclose(r * x, (x_u - x) / (x_u - 1.0), rtol=1e-12)
    # a longer beam has a steeper envelope: the same energy in a larger volume
    assert teeth.ultimate_strain_ratio[0] > teeth.ultimate_strain_ratio[1]
    assert teeth.ultimate_strain_ratio[1] > teeth.ultimate_strain_ratio[2]
    assert np.all((teeth.ripple > 0) & (teeth.ripple < 1))


@pytest.mark.parametrize("n", [2, 5, 10, 50])
def test_each_tooth_divides_the_stiffness_by_one_factor_down_to_a_last_stress_of_ft_over_n(n):
    """The teeth of sequentially linear analysis: r_k = a^-k, the same ripple 1 - 1/a
    after every tooth but the last, which ends on the envelope at f_t / n."""
    teeth = SawtoothLaw(G_F, teeth=n).teeth_of(34e9, [0.002, 0.004], EPS_CR)
    r, x = teeth.stiffness_ratio, teeth.threshold_ratio
    factor = r[:, :-1] / r[:, 1:]
    np.testing.assert_allclose(factor, np.broadcast_to(factor[:, :1], factor.shape), rtol=1e-12)
    np.testing.assert_allclose(r[:, -1] * x[:, -1], 1.0 / n, rtol=1e-12)
    # the stress right after tooth k over the envelope's there: 1 / a
    dip = 1.0 - r[:, 1:] / r[:, :-1]
    np.testing.assert_allclose(dip, 1.0 - 1.0 / factor, rtol=1e-12)
    ripple = np.maximum(dip.max(axis=1), r[:, -1] * x[:, -1])  # the last tooth: 1 / n
    np.testing.assert_allclose(teeth.ripple, ripple, rtol=1e-12)
    if n >= 10:  # at 2 mm cells the first tooth keeps more than a third of the stiffness
        assert r[0, 1] > 0.33


def test_a_beam_too_long_for_its_fracture_energy_is_refused():
    # E eps^2 l / 2 = 30e9 * 1.44e-8 * 1 / 2 = 216 J/m^2 > 100
    with pytest.raises(InputError, match="1 m long stores 2.16 times 100 N/m"):
        SawtoothLaw(G_F).teeth_of(30e9, [1.0], EPS_CR)
    with pytest.raises(ValueError, match="teeth must be at least 2"):
        SawtoothLaw(G_F, teeth=1)


def pulled_beam(teeth: int):
    """Two square cells, one beam, pulled along its axis well past its failure."""
    lattice = square_grid_lattice(2, 1, 0.002)
    assert lattice.n_beams == 1
    softening = SawtoothLaw(G_F, teeth=teeth)
    table = softening.teeth_of(lattice.beam_modulus, lattice.beam_length, EPS_CR)
    end = 1.2 * table.ultimate_strain_ratio[0] * EPS_CR * float(lattice.beam_length[0])
    # the far cell free to turn, on a soft rotational spring that holds it once apart
    prescribed = np.r_[dof([0], "ux"), dof([0, 1], "uy"), dof([0], "theta"), dof([1], "ux")]
    rate = np.r_[0.0, 0.0, 0.0, 0.0, 1.0]
    measure = np.zeros(lattice.n_dofs)
    measure[dof([1], "ux")] = 1.0
    stage = Stage(
        "tension", prescribed, rate, end=end, displacement_measure=measure, force_measure=measure
    )
    solver = FractureSolver(
        lattice,
        FailureCriterion(EPS_CR, THETA_CR),
        ContactLaw(0.3, normal_stiffness_factor=1e-12, tangential_stiffness_factor=1e-12),
        foundation=Foundation(dof([1], "theta"), 1e-6),
        failure_law=softening,
    )
    return lattice, table, solver.run([stage])


@pytest.mark.parametrize("teeth", [2, 10, 50])
def test_one_beam_in_tension_follows_its_teeth_and_dissipates_gf_times_its_facet(teeth):
    lattice, table, result = pulled_beam(teeth)
    soften, breaks = result.kind == "soften", result.kind == "break"
    assert soften.sum() == teeth - 1 and breaks.sum() == 1
    assert not result.intact[0]
    # each tooth ends where the envelope is: strain x_k eps_cr, force r_k x_k f_t A
    events = soften | breaks
    x, r = table.threshold_ratio[0], table.stiffness_ratio[0]
    np.testing.assert_allclose(result.beam_strain[events], x * EPS_CR, rtol=1e-9)
    f_t_area = lattice.beam_modulus * EPS_CR * float(lattice.beam_area[0])
    np.testing.assert_allclose(result.force[events], r * x * f_t_area, rtol=1e-9)
    # the energy: G_F times the facet area, whatever the number of teeth
    facet_area = float(lattice.facet_length[0] * lattice.thickness)
    assert result.released_energy[-1] == pytest.approx(G_F * facet_area, rel=1e-9)
    # alone, the beam gives up all that is released: no redistribution
    assert result.beam_dissipated_energy == pytest.approx(G_F * facet_area, rel=1e-9)
    np.testing.assert_allclose(result.beam_dissipated_each, [G_F * facet_area], rtol=1e-9)
    assert result.softening_released_energy == pytest.approx(
        G_F * facet_area
        - 0.5
        * r[-1]
        * (x[-1] * EPS_CR) ** 2
        * lattice.beam_modulus
        * float(lattice.beam_area[0] * lattice.beam_length[0]),
        rel=1e-9,
    )
    assert result.energy_balance_error < 1e-9


def test_events_split_the_released_energy_by_mechanism():
    _, table, result = pulled_beam(10)
    # each event's running totals: softening at the teeth, removal at the last break
    np.testing.assert_allclose(
        result.released_softening + result.released_removal + result.released_contact,
        result.released_energy,
        rtol=1e-12,
        atol=1e-18,
    )
    assert result.released_softening[-1] == result.softening_released_energy
    assert result.released_contact[-1] == result.contact_released_energy
    soften = np.flatnonzero(result.kind == "soften")
    # nothing is removed before the beam breaks, and the teeth release nothing after it
    np.testing.assert_allclose(result.released_removal[: soften[-1] + 1], 0.0, atol=1e-18)
    assert result.released_removal[-1] > 0
    assert result.released_softening[-1] == result.released_softening[soften[-1] + 1]
    # released energy grows tooth by tooth
    assert np.all(np.diff(result.released_softening[soften]) > 0)


def test_a_beam_steps_through_its_teeth_and_is_removed_at_the_last():
    lattice = square_grid_lattice(3, 2, 0.002)
    beams = SawtoothLaw(G_F, teeth=4).on(lattice, FailureCriterion(EPS_CR, THETA_CR))
    beams.start_stage(1.0)
    x, r = beams.teeth.threshold_ratio[0], beams.teeth.stiffness_ratio[0]
    kinds = []
    for k in range(4):
        # the thresholds of the next event: those of the beam's tooth
        assert beams.criterion.critical_strain[0] == pytest.approx(x[k] * EPS_CR, rel=1e-14)
        assert beams.criterion.critical_rotation[0] == pytest.approx(x[k] * THETA_CR, rel=1e-14)
        event = beams.next_event(0)
        kinds.append(event.kind)
        if k < 3:
            assert event.stiffness_ratio == r[k + 1] / r[k]
            before = beams.state()
        else:
            assert event == REMOVAL
        beams.advance(0, event)
    assert kinds == ["soften", "soften", "soften", "break"]
    assert list(beams.tooth[:1]) == [3] and not beams.tooth[1:].any()
    # the other beams keep their first thresholds
    np.testing.assert_array_equal(beams.criterion.critical_strain[1:], EPS_CR)
    # a stage scales every beam's thresholds at its tooth; a state is a copy
    beams.start_stage(2.0)
    assert beams.criterion.critical_strain[0] == pytest.approx(2 * x[3] * EPS_CR, rel=1e-14)
    np.testing.assert_array_equal(beams.criterion.critical_strain[1:], 2 * EPS_CR)
    assert before[0] == 2
    # the index of a state uses the teeth of that state: a beam at tooth 3's threshold
    deformation = np.zeros(3 * lattice.n_beams)
    deformation[0::3] = x[3] * EPS_CR * lattice.beam_length
    assert beams.failure_index(deformation)[0] == pytest.approx(0.25, rel=1e-12)
    assert beams.failure_index(deformation, before)[0] == pytest.approx(
        0.25 * (x[3] / x[2]) ** 2, rel=1e-12
    )


def test_the_summary_splits_the_energy_when_beams_soften():
    _, _, result = pulled_beam(10)
    law = SawtoothLaw(G_F, teeth=10)
    summary = law.summary(result, result.stage == "tension")
    assert summary["n_soften_events"] == 9
    assert summary["dissipated_energy_softening_J"] == result.softening_released_energy > 0
    assert summary["dissipated_energy_in_beams_J"] == result.beam_dissipated_energy
    assert law.fracture_energy == G_F and law.name == "sawtooth"
