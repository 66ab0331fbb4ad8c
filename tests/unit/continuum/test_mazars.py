"""Mazars' law at points: damage functions, weights, equivalent strain, tangent, history."""

import numpy as np
import pytest

from beamparticle.continuum.mazars import (
    MaterialState,
    MazarsLaw,
    damage_function,
    damage_function_derivative,
    damage_weights,
    equivalent_strain,
    plane_stress_stiffness,
    principal_strains,
    scaled_tension_curve,
    scaled_tension_damage,
    update_material,
)

LAW = MazarsLaw(34e9, 0.2, 1e-4, 1.0, 1e4, 1.2, 1500.0, 1.06)


def rotated(strain, angle):
    """Voigt strain (xx, yy, gamma) rotated by `angle` (rad)."""
    tensor = np.array([[strain[0], strain[2] / 2], [strain[2] / 2, strain[1]]])
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    turned = rotation @ tensor @ rotation.T
    return np.array([turned[0, 0], turned[1, 1], 2 * turned[0, 1]])


def test_damage_function_edges():
    k0 = 1e-4
    assert damage_function(0.5 * k0, k0, 1.0, 1e4) == 0.0
    assert damage_function(k0, k0, 1.0, 1e4) == pytest.approx(0.0, abs=1e-15)
    # continuity just above the threshold
    assert damage_function(k0 * (1 + 1e-9), k0, 1.0, 1e4) < 1e-8
    # A < 1: D -> 1 - (1 - A) k0 / kappa, the stress plateau
    kappa = 0.05
    assert damage_function(kappa, k0, 0.8, 1e4) == pytest.approx(1 - 0.2 * k0 / kappa)
    # A_c > 1 exceeds 1 at large kappa: clipped
    assert damage_function(0.1, k0, 1.2, 1500.0) == 1.0


def test_damage_derivative_matches_differences():
    kappa = np.array([1.2e-4, 3e-4, 8e-4, 2e-3])
    for a, b in [(1.0, 1e4), (0.8, 2e4), (1.2, 1500.0)]:
        step = 1e-10
        numeric = (
            damage_function(kappa + step, 1e-4, a, b) - damage_function(kappa - step, 1e-4, a, b)
        ) / (2 * step)
        exact = damage_function_derivative(kappa, 1e-4, a, b)
        inside = damage_function(kappa, 1e-4, a, b) < 1
        np.testing.assert_allclose(exact[inside], numeric[inside], rtol=1e-5, atol=1e-3)


def test_equivalent_strain_of_uniaxial_states():
    eps = 2e-4
    nu = LAW.poisson_ratio
    # uniaxial stress in tension: lateral strains are negative
    assert equivalent_strain(np.array([eps, -nu * eps, 0.0]), nu) == pytest.approx(eps)
    # uniaxial compression: the two lateral extensions count
    value = equivalent_strain(np.array([-eps, nu * eps, 0.0]), nu)
    assert value == pytest.approx(np.sqrt(2) * nu * eps)
    # equibiaxial compression in plane stress: only eps_zz is an extension
    value = equivalent_strain(np.array([-eps, -eps, 0.0]), nu)
    assert value == pytest.approx(2 * nu / (1 - nu) * eps)


def test_principal_strains_of_pure_shear():
    eps_1, eps_2, direction = principal_strains(np.array([0.0, 0.0, 2e-4]))
    assert eps_1 == pytest.approx(1e-4) and eps_2 == pytest.approx(-1e-4)
    np.testing.assert_allclose(np.abs(direction), [np.sqrt(0.5)] * 2)


@pytest.mark.parametrize("angle", [0.3, 1.1, 2.5])
def test_response_does_not_depend_on_the_axes(angle):
    strain = np.array([3e-4, -5e-5, 1.2e-4])
    state = MaterialState.virgin((1,), LAW)
    first = update_material(strain[None], state, LAW, tangent=False)
    second = update_material(rotated(strain, angle)[None], state, LAW, tangent=False)
    assert second.state.damage[0] == pytest.approx(first.state.damage[0], rel=1e-12)
    assert second.equivalent_strain[0] == pytest.approx(first.equivalent_strain[0], rel=1e-12)
    np.testing.assert_allclose(second.stress[0], rotated_stress(first.stress[0], angle), atol=1)


def rotated_stress(stress, angle):
    tensor = np.array([[stress[0], stress[2]], [stress[2], stress[1]]])
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    turned = rotation @ tensor @ rotation.T
    return np.array([turned[0, 0], turned[1, 1], turned[0, 1]])


def test_weights_of_pure_states():
    nu = LAW.poisson_ratio
    strain = np.array([[2e-4, -nu * 2e-4, 0.0], [-2e-4, nu * 2e-4, 0.0], [1e-4, -1e-4, 5e-5]])
    alpha_t, alpha_c = damage_weights(strain, nu)
    np.testing.assert_allclose(alpha_t[:2], [1.0, 0.0], atol=1e-12)
    assert 0 < alpha_t[2] < 1
    np.testing.assert_allclose(alpha_t + alpha_c, 1.0)


STATES = [
    [3e-4, -6e-5, 5e-5],
    [3e-4, -6e-5, 1e-4],
    [2.7e-4, -1.3e-4, 7e-5],
    [8e-5, 2.1e-4, -2.6e-5],
    [-4.6e-4, -4.4e-5, -2.5e-4],
    [2e-3, 1e-4, 3e-4],
]


# (strain, band scale) pairs; the last strain breaks the local law (D = 1 - 6e-9: the
# stress is round-off), so it is checked with stretched softening only.
CASES = [(s, scale) for s in STATES[:-1] for scale in (1.0, 5.0, 118.0)] + [
    (STATES[-1], 5.0),
    (STATES[-1], 118.0),
]


@pytest.mark.parametrize(("strain", "scale"), CASES)
def test_tangent_matches_finite_differences(strain, scale):
    strain = np.array(strain)
    state = MaterialState(np.full(1, 1e-4), np.zeros(1), np.full(1, scale))
    update = update_material(strain[None], state, LAW)
    assert 0 < update.state.damage[0] < 1
    step = 1e-11
    numeric = np.zeros((3, 3))
    for j in range(3):
        plus, minus = strain.copy(), strain.copy()
        plus[j] += step
        minus[j] -= step
        numeric[:, j] = (
            update_material(plus[None], state, LAW).stress[0]
            - update_material(minus[None], state, LAW).stress[0]
        ) / (2 * step)
    error = np.abs(update.tangent[0] - numeric).max() / np.abs(numeric).max()
    assert error < 1e-5


def test_unloading_is_elastic_with_the_damaged_stiffness():
    state = MaterialState.virgin((1,), LAW)
    loaded = update_material(np.array([[5e-4, -1e-4, 0.0]]), state, LAW)
    damage = loaded.state.damage[0]
    assert 0 < damage < 1
    unloaded_strain = np.array([[2e-4, -4e-5, 1e-5]])
    unloaded = update_material(unloaded_strain, loaded.state, LAW)
    assert unloaded.state.damage[0] == damage
    assert not unloaded.loading[0]
    expected = (1 - damage) * plane_stress_stiffness(34e9, 0.2) @ unloaded_strain[0]
    np.testing.assert_allclose(unloaded.stress[0], expected, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(unloaded.tangent[0], (1 - damage) * LAW.stiffness, rtol=1e-12)


def test_damage_never_decreases_when_the_weights_change():
    state = MaterialState.virgin((1,), LAW)
    tension = update_material(np.array([[4e-4, -8e-5, 0.0]]), state, LAW)
    # same kappa reached in compression, where D_c < D_t
    compression = update_material(np.array([[-1e-3, 2e-4, 0.0]]), tension.state, LAW)
    assert compression.state.damage[0] >= tension.state.damage[0]


def test_inputs_are_not_changed():
    strain = np.array([[4e-4, -8e-5, 1e-5]])
    state = MaterialState.virgin((1,), LAW)
    kept = (strain.copy(), state.kappa.copy(), state.damage.copy())
    update_material(strain, state, LAW)
    np.testing.assert_array_equal(strain, kept[0])
    np.testing.assert_array_equal(state.kappa, kept[1])
    np.testing.assert_array_equal(state.damage, kept[2])


def _fields(update):
    state = update.state
    return (update.stress, update.tangent, state.kappa, state.damage, update.loading)


def test_recorded_history_damage_changes_no_update():
    """An update from a state that records its damage functions equals one from scratch,
    also where the record is stale (kappa or the stretch changed since)."""
    rng = np.random.default_rng(4)
    strain = rng.normal(0.0, 4e-4, (40, 3))
    scale = np.where(rng.random(40) < 0.5, 1.0, 30.0)
    first = update_material(strain, MaterialState.virgin((40,), LAW).with_band_scale(scale), LAW)
    recorded = first.state
    assert recorded.history_damage is not None
    bare = MaterialState(recorded.kappa, recorded.damage, recorded.band_scale)
    # a smaller strain everywhere but at a few points, which load further
    second = 0.5 * strain
    second[:5] = 3.0 * strain[:5]
    for a, b in zip(
        _fields(update_material(second, recorded, LAW)),
        _fields(update_material(second, bare, LAW)),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)
    # stale records: kappa raised and the stretch changed behind the record's back
    kappa = recorded.kappa.copy()
    kappa[10:15] *= 1.7
    band = recorded.band_scale.copy()
    band[20:25] = 80.0
    stale = MaterialState(kappa, recorded.damage, band, recorded.history_damage)
    fresh = MaterialState(kappa, recorded.damage, band)
    for a, b in zip(
        _fields(update_material(second, stale, LAW)),
        _fields(update_material(second, fresh, LAW)),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)
    # a selection keeps its part of the record
    part = recorded.select(slice(3, 9))
    np.testing.assert_array_equal(
        part.history_damage.tension, recorded.history_damage.tension[3:9]
    )


def test_scale_one_is_the_local_law():
    kappa = np.linspace(1e-4, 2e-3, 7)
    local = damage_function(kappa, 1e-4, 1.0, 1e4)
    scaled, _ = scaled_tension_damage(kappa, 1e-4, 1.0, 1e4, 1.0)
    np.testing.assert_array_equal(scaled, local)


@pytest.mark.parametrize("scale", [1.5, 30.0, 1000.0])
def test_scaled_law_keeps_stress_and_stretches_inelastic_strain(scale):
    reference = np.linspace(1e-4, 3e-3, 40)
    strain, stress = scaled_tension_curve(reference, LAW, scale)
    damage, _ = scaled_tension_damage(strain, 1e-4, 1.0, 1e4, scale)
    # absolute tolerance: far in the tail 1 - D is a difference of nearly equal numbers
    np.testing.assert_allclose(
        LAW.young_modulus * strain * (1 - damage), stress, rtol=1e-9, atol=1e-6 * 3.4e6
    )
    # peak stress kept: E kappa_0 (B_t kappa_0 = 1 puts the local peak at kappa_0)
    assert stress.max() == pytest.approx(LAW.young_modulus * 1e-4, rel=1e-12)
    local_inelastic = reference - stress / LAW.young_modulus
    np.testing.assert_allclose(strain - stress / LAW.young_modulus, scale * local_inelastic)


@pytest.mark.parametrize("scale", [1.5, 30.0, 1000.0])
def test_scaled_hardening_law_stretches_only_its_softening(scale):
    law = MazarsLaw(34e9, 0.2, 0.65e-4, 1.0, 1e4)  # peak at 1 / B_t = 1e-4
    reference = np.linspace(0.7e-4, 3e-3, 60)
    strain, stress = scaled_tension_curve(reference, law, scale)
    damage, slope = scaled_tension_damage(strain, 0.65e-4, 1.0, 1e4, scale)
    np.testing.assert_allclose(
        law.young_modulus * strain * (1 - damage), stress, rtol=1e-9, atol=1e-6 * 2.4e6
    )
    rising = reference <= 1e-4
    np.testing.assert_array_equal(damage[rising], damage_function(strain[rising], 0.65e-4, 1, 1e4))
    # dD/dkappa against central differences on the softening branch
    step = 1e-9
    up, _ = scaled_tension_damage(strain + step, 0.65e-4, 1.0, 1e4, scale)
    down, _ = scaled_tension_damage(strain - step, 0.65e-4, 1.0, 1e4, scale)
    softening = ~rising & (damage < 0.99)
    np.testing.assert_allclose(slope[softening], ((up - down) / (2 * step))[softening], rtol=1e-4)


def test_each_point_is_solved_as_if_alone():
    # The iteration gathers the points still iterating: a point's damage must not depend
    # on the others (a point with an extreme stretch takes all 100 iterations).
    rng = np.random.default_rng(3)
    kappa = 10 ** rng.uniform(-4.3, -1.5, 60)
    scale = 10 ** rng.uniform(0.0, 8.0, 60)
    damage, slope = scaled_tension_damage(kappa, 0.5e-4, 1.0, 1e4, scale)
    alone = [
        scaled_tension_damage(k[None], 0.5e-4, 1.0, 1e4, s)
        for k, s in zip(kappa, scale, strict=True)
    ]
    np.testing.assert_array_equal(damage, [d[0] for d, _ in alone])
    np.testing.assert_array_equal(slope, [s[0] for _, s in alone])
    strain, stress = scaled_tension_curve(np.array([2e-4, 1e-3]), LAW, 1e8)
    extreme, _ = scaled_tension_damage(strain, 1e-4, 1.0, 1e4, 1e8)
    np.testing.assert_allclose(
        LAW.young_modulus * strain * (1 - extreme), stress, rtol=1e-9, atol=1e-6 * 3.4e6
    )
