"""The continuum bending run: controls and stop reasons in the lattice's vocabulary."""

import numpy as np
import pytest

from beamparticle.continuum.bending import ContinuumBendingLoading, run_continuum_bending
from beamparticle.continuum.bending_setup import continuum_bending_setup, weakened_centre
from beamparticle.continuum.mazars import MazarsLaw
from beamparticle.continuum.mesh import MeshSizes
from beamparticle.geometry.specimen import BendingLayout, Specimen
from beamparticle.stopping import StopReason

LAW = MazarsLaw(34e9, 0.2)
COARSE = MeshSizes(element_size=0.01, coarse_element_size=0.02, refined_width=0.1)


@pytest.fixture(scope="module")
def setup():
    return continuum_bending_setup(Specimen(notch_depth=0.05), BendingLayout(), COARSE)


@pytest.mark.parametrize("control", ["crack_opening", "displacement"])
def test_elastic_steps_run_out_as_max_events(setup, control):
    loading = ContinuumBendingLoading(control=control, max_steps=3, step_fraction=0.1)
    result = run_continuum_bending(setup, LAW, loading=loading)
    assert result.stop_reason is StopReason.MAX_EVENTS
    assert result.stop_detail.startswith("the 3 steps of max_steps ran out at a deflection of")
    summary = result.summary()
    assert summary["stop_reason"] == "max_events" and summary["stop_detail"] == result.stop_detail
    # before any damage the force is proportional to the deflection
    stiffness = result.force[1:] / result.displacement[1:]
    np.testing.assert_allclose(stiffness, stiffness[0], rtol=1e-9)


def test_displacement_limit_stops_the_test(setup):
    loading = ContinuumBendingLoading(control="displacement", max_displacement=1e-5)
    result = run_continuum_bending(setup, LAW, loading=loading)
    assert result.stop_reason is StopReason.MAX_DISPLACEMENT
    assert result.displacement[-1] >= 1e-5 > result.displacement[-2]
    assert "max_displacement 0.01 mm" in result.stop_detail


def test_post_peak_force_fraction_stops_the_test(setup):
    loading = ContinuumBendingLoading(stop_force_fraction=0.8, max_displacement=1e-3)
    result = run_continuum_bending(setup, LAW, loading=loading)
    assert result.stop_reason is StopReason.FORCE_FRACTION
    assert result.force[-1] <= 0.8 * result.peak_force
    assert f"of its peak {result.peak_force:.4g} N" in result.stop_detail


def test_the_imperfection_weakens_one_column_at_mid_span_of_an_unnotched_beam():
    specimen = Specimen(notch_depth=0.0)
    unnotched = continuum_bending_setup(specimen, BendingLayout(), COARSE)
    state = weakened_centre(unnotched, LAW, 0.01)
    x = unnotched.discretisation.corners.mean(axis=1)[:, 0]
    weakened = np.unique(np.nonzero(state.damage)[0])
    np.testing.assert_allclose(state.damage[weakened], 0.01)
    # one column, full depth, centred on mid-span
    np.testing.assert_allclose(x[weakened], specimen.length / 2, atol=1e-12)
    heights = unnotched.discretisation.corners.mean(axis=1)[weakened, 1]
    assert len(weakened) == round(specimen.height / COARSE.element_size)
    assert (
        heights.min() < COARSE.element_size < specimen.height - COARSE.element_size < heights.max()
    )
    assert not weakened_centre(unnotched, LAW, 0.0).damage.any()


def test_a_notched_beam_starts_undamaged(setup):
    assert not weakened_centre(setup, LAW, 0.01).damage.any()


def test_the_weakened_column_softens_the_beam_only_slightly():
    unnotched = continuum_bending_setup(Specimen(notch_depth=0.0), BendingLayout(), COARSE)
    loading = ContinuumBendingLoading(control="displacement", max_steps=1, step_fraction=0.1)

    def stiffness(damage):
        result = run_continuum_bending(unnotched, LAW, loading=loading, centre_damage=damage)
        return result.force[-1] / result.displacement[-1]

    ratio = stiffness(0.01) / stiffness(0.0)
    assert 0.995 < ratio < 1.0  # a 1 cm column of the 0.8 m span, 1 % softer
