"""Mazars' isotropic damage law as vectorised pure functions, for plane stress.

The law of Mazars (1984, *Application de la mécanique de l'endommagement au
comportement non linéaire et à la rupture du béton de structure*, thèse de doctorat
d'État, Université Paris 6; 1986, "A description of micro- and macroscale damage of
concrete structures", Eng. Fract. Mech. 25(5-6)), as in the Code_Aster reference
manual R7.01.08:

- equivalent strain from the positive principal strains of the mechanical strain,
  ``eps_eq = sqrt(sum_i <eps_i>+^2)`` (the out-of-plane strain of plane stress
  included, so that a uniaxial compression damages through its lateral extension);
- history ``kappa = max(kappa_0, max over time of eps_eq)``;
- ``D_t,c(kappa) = 1 - (1 - A_t,c) kappa_0 / kappa - A_t,c exp(-B_t,c (kappa - kappa_0))``;
- ``D = alpha_t^beta D_t + alpha_c^beta D_c`` with the weights ``alpha_t`` (share of the
  positive strains due to the positive effective stresses) and ``alpha_c = 1 - alpha_t``;
- ``sigma = (1 - D) C : eps`` with ``C`` the plane stress Hooke matrix.

A crack band (see :mod:`beamparticle.continuum.regularisation`) stretches the
inelastic strain of the tensile softening by a factor ``s`` per point
(:func:`scaled_tension_damage`); ``s = 1`` is Mazars' local law.

Strains and stresses are Voigt vectors ``(xx, yy, xy)`` with the engineering shear
strain ``gamma_xy`` (so ``sigma . eps`` is the energy density). Every function works on
arrays of points (the leading axes), never loops over them, and returns new arrays.

``D`` never decreases (the Mazars formula can, when the weights change at constant
``kappa``, e.g. tension turning to compression): the update keeps ``max(D_old, D)``,
as Code_Aster does.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

__all__ = [
    "MazarsLaw",
    "MaterialState",
    "HistoryDamage",
    "MaterialUpdate",
    "plane_stress_stiffness",
    "principal_strains",
    "out_of_plane_strain",
    "equivalent_strain",
    "damage_function",
    "damage_function_derivative",
    "damage_and_slope",
    "tension_peak_strain",
    "scaled_tension_damage",
    "damage_weights",
    "update_material",
    "uniaxial_tension_stress",
    "uniaxial_compression_stress",
    "scaled_tension_curve",
    "tension_plateau_stress",
]


@dataclass(frozen=True)
class MazarsLaw:
    """Parameters of Mazars' law with the elastic constants.

    Parameters
    ----------
    young_modulus : float
        Young's modulus ``E`` (Pa).
    poisson_ratio : float
        Poisson ratio ``nu``.
    damage_threshold : float
        ``kappa_0``, the equivalent strain at damage onset.
    tension_a, tension_b : float
        ``A_t`` (0 to 1; below 1 the tensile stress levels off at
        ``(1 - A_t) E kappa_0``) and ``B_t``.
    compression_a, compression_b : float
        ``A_c`` and ``B_c``.
    beta : float
        Exponent of the weights, ``alpha^beta`` (1.06 improves the response in shear).
    """

    young_modulus: float
    poisson_ratio: float
    damage_threshold: float = 1.0e-4
    tension_a: float = 1.0
    tension_b: float = 1.0e4
    compression_a: float = 1.2
    compression_b: float = 1500.0
    beta: float = 1.06

    @property
    def stiffness(self) -> np.ndarray:
        """Plane stress Hooke matrix (3, 3) in Pa."""
        return plane_stress_stiffness(self.young_modulus, self.poisson_ratio)


@dataclass(frozen=True, eq=False)
class HistoryDamage:
    """The damage functions of a history, kept so that the next update reuses them.

    ``tension``, ``tension_slope`` and ``compression`` are ``D_t``, ``dD_t/dkappa``
    (:func:`scaled_tension_damage`) and ``D_c`` at the history ``kappa`` with the
    stretch ``scale``. They depend on those two arrays only, and within a load step
    most points keep both (only the loading points raise ``kappa``):
    :func:`update_material` recomputes them only where ``kappa`` or ``scale``
    differ from the ones recorded here, compared value by value, so a stale record
    can never be used.
    """

    kappa: np.ndarray
    scale: np.ndarray
    tension: np.ndarray
    tension_slope: np.ndarray
    compression: np.ndarray

    def select(self, index) -> HistoryDamage:
        """Return the record of the points `index` (any numpy index)."""
        return HistoryDamage(
            self.kappa[index],
            self.scale[index],
            self.tension[index],
            self.tension_slope[index],
            self.compression[index],
        )


@dataclass(frozen=True)
class MaterialState:
    """History of the law at every point: arrays of one shape (the points).

    ``kappa`` is the largest equivalent strain reached (at least ``kappa_0``),
    ``damage`` the damage ``D``, ``band_scale`` the stretch ``s`` of the tensile
    inelastic strain (a crack band sets it when the point starts to damage; NaN
    until then, which counts as 1). ``history_damage`` optionally records the damage
    functions at ``kappa`` (:class:`HistoryDamage`; a cache, not part of the state).
    """

    kappa: np.ndarray
    damage: np.ndarray
    band_scale: np.ndarray
    history_damage: HistoryDamage | None = field(default=None, repr=False, compare=False)

    @classmethod
    def virgin(cls, shape: tuple[int, ...], law: MazarsLaw) -> MaterialState:
        """Return the undamaged state of `shape` points."""
        return cls(
            kappa=np.full(shape, law.damage_threshold),
            damage=np.zeros(shape),
            band_scale=np.full(shape, np.nan),
        )

    def with_band_scale(self, band_scale: np.ndarray) -> MaterialState:
        return replace(self, band_scale=np.asarray(band_scale, dtype=float))

    def select(self, index) -> MaterialState:
        """Return the state of the points `index` (any numpy index)."""
        known = self.history_damage
        return MaterialState(
            self.kappa[index],
            self.damage[index],
            self.band_scale[index],
            None if known is None else known.select(index),
        )


@dataclass(frozen=True, eq=False)
class MaterialUpdate:
    """Result of :func:`update_material` at every point.

    ``stress`` (..., 3) in Pa; ``state`` the trial history; ``equivalent_strain``
    (...); ``loading`` (...) true where damage grows. ``tangent`` (..., 3, 3) is the
    material tangent ``d sigma / d eps`` (Pa), computed by ``tangent_of`` when first
    read (a rejected trial of a line search never computes it), or None when not
    asked.
    """

    stress: np.ndarray
    state: MaterialState
    equivalent_strain: np.ndarray
    loading: np.ndarray
    tangent_of: Callable[[], np.ndarray] | None = field(default=None, repr=False)

    @cached_property
    def tangent(self) -> np.ndarray | None:
        """The material tangent (..., 3, 3) in Pa, or None."""
        return None if self.tangent_of is None else self.tangent_of()


def plane_stress_stiffness(young_modulus: float, poisson_ratio: float) -> np.ndarray:
    """Return the plane stress Hooke matrix (3, 3) in Pa, Voigt ``(xx, yy, xy)``.

    The shear entry is the shear modulus: the strain vector holds ``gamma_xy``.
    """
    factor = young_modulus / (1.0 - poisson_ratio**2)
    return factor * np.array(
        [[1.0, poisson_ratio, 0.0], [poisson_ratio, 1.0, 0.0], [0.0, 0.0, (1 - poisson_ratio) / 2]]
    )


def principal_strains(strain: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the in-plane principal strains ``(eps_1 >= eps_2)`` and the direction of eps_1.

    Parameters
    ----------
    strain : numpy.ndarray
        (..., 3) Voigt strains ``(eps_xx, eps_yy, gamma_xy)``.

    Returns
    -------
    eps_1, eps_2 : numpy.ndarray
        (...) principal strains.
    direction : numpy.ndarray
        (..., 2) unit vector along ``eps_1`` (``(1, 0)`` for an isotropic strain).
    """
    strain = np.asarray(strain, dtype=float)
    mean = 0.5 * (strain[..., 0] + strain[..., 1])
    half_difference = 0.5 * (strain[..., 0] - strain[..., 1])
    half_shear = 0.5 * strain[..., 2]
    radius = np.hypot(half_difference, half_shear)
    # cos and sin of twice the principal angle, then half-angle formulas.
    isotropic = radius == 0
    safe_radius = np.where(isotropic, 1.0, radius)
    cos_double = np.where(isotropic, 1.0, half_difference / safe_radius)
    sin_double = np.where(isotropic, 0.0, half_shear / safe_radius)
    cos_angle = np.sqrt(np.maximum(0.5 * (1.0 + cos_double), 0.0))
    sin_angle = np.copysign(np.sqrt(np.maximum(0.5 * (1.0 - cos_double), 0.0)), sin_double)
    direction = np.stack([cos_angle, sin_angle], axis=-1)
    return mean + radius, mean - radius, direction


def out_of_plane_strain(strain: np.ndarray, poisson_ratio: float) -> np.ndarray:
    """Return ``eps_zz = -nu / (1 - nu) (eps_xx + eps_yy)``, the plane stress condition."""
    strain = np.asarray(strain, dtype=float)
    return -poisson_ratio / (1.0 - poisson_ratio) * (strain[..., 0] + strain[..., 1])


def equivalent_strain(strain: np.ndarray, poisson_ratio: float) -> np.ndarray:
    """Return Mazars' equivalent strain ``sqrt(sum <eps_i>+^2)`` of plane stress strains.

    `strain` is (..., 3) Voigt; the three principal strains are the two in-plane ones
    and ``eps_zz`` of :func:`out_of_plane_strain`.
    """
    eps_1, eps_2, _ = principal_strains(strain)
    eps_3 = out_of_plane_strain(strain, poisson_ratio)
    positive = np.maximum
    return np.sqrt(positive(eps_1, 0) ** 2 + positive(eps_2, 0) ** 2 + positive(eps_3, 0) ** 2)


def damage_function(kappa, threshold: float, a, b) -> np.ndarray:
    """Return ``D(kappa) = 1 - (1 - A) kappa_0 / kappa - A exp(-B (kappa - kappa_0))``.

    Zero for ``kappa <= kappa_0``, clipped to [0, 1] (with ``A_c > 1`` the formula
    exceeds 1 at large ``kappa``). `a`, `b` may be arrays broadcast with `kappa`.
    """
    return damage_and_slope(kappa, threshold, a, b)[0]


def damage_function_derivative(kappa, threshold: float, a, b) -> np.ndarray:
    """Return ``dD/dkappa`` of :func:`damage_function` (zero where D is at 0 or 1)."""
    return damage_and_slope(kappa, threshold, a, b)[1]


def damage_and_slope(kappa, threshold: float, a, b) -> tuple[np.ndarray, np.ndarray]:
    """Return :func:`damage_function` and its derivative, the exponential computed once."""
    kappa = np.asarray(kappa, dtype=float)
    excess = kappa - threshold
    safe_kappa = np.maximum(kappa, threshold)
    decay = np.exp(-b * np.maximum(excess, 0.0))
    value = np.clip(1.0 - (1.0 - a) * threshold / safe_kappa - a * decay, 0.0, 1.0)
    slope = (1.0 - a) * threshold / safe_kappa**2 + a * b * decay
    return value, np.where((excess > 0) & (value > 0) & (value < 1), slope, 0.0)


def damage_weights(strain: np.ndarray, poisson_ratio: float) -> tuple[np.ndarray, np.ndarray]:
    """Return Mazars' weights ``(alpha_t, alpha_c)`` of plane stress strains.

    ``alpha_t = sum_i H(eps_i) eps_t,i eps_i / eps_eq^2`` where ``eps_t`` is the strain
    of the positive part of the effective stress (``C^-1 <C eps>+``) in the principal
    axes; ``alpha_c = 1 - alpha_t``. Points without a positive strain get
    ``alpha_t = 1``, ``alpha_c = 0`` (their damage does not grow anyway).
    """
    alpha_t, _ = _tension_weight(strain, poisson_ratio, gradient=False)
    return alpha_t, 1.0 - alpha_t


def _tension_weight(strain, poisson_ratio, *, gradient: bool, principal=None):
    """Return ``alpha_t`` and, if asked, ``d alpha_t / d eps`` (..., 3) in Voigt form.

    ``alpha_t`` depends on the principal strains only, so its gradient is
    ``sum_a (d alpha_t / d eps_a) n_a (x) n_a`` over the in-plane principal axes.
    `principal` is the result of :func:`principal_strains` if already known.
    """
    eps_1, eps_2, direction = principal if principal is not None else principal_strains(strain)
    nu = poisson_ratio
    dzz = -nu / (1 - nu)
    eps_3 = dzz * (eps_1 + eps_2)
    k = 1.0 / (1 - nu**2)
    # Principal effective stresses in units of E (plane stress: sigma_3 = 0).
    sigma_1, sigma_2 = k * (eps_1 + nu * eps_2), k * (eps_2 + nu * eps_1)
    on_1, on_2 = sigma_1 > 0, sigma_2 > 0
    p1, p2 = np.where(on_1, sigma_1, 0.0), np.where(on_2, sigma_2, 0.0)
    tension = (p1 - nu * p2, p2 - nu * p1, -nu * (p1 + p2))
    principal = (eps_1, eps_2, eps_3)
    extension = tuple(np.maximum(e, 0.0) for e in principal)
    numerator = sum(t * x for t, x in zip(tension, extension, strict=True))
    norm = sum(x * x for x in extension)
    has_extension = norm > 1e-60  # (a strain of 1e-30 is round-off; its square would underflow)
    safe_norm = np.where(has_extension, norm, 1.0)
    raw = np.where(has_extension, numerator / safe_norm, 1.0)
    alpha_t = np.clip(raw, 0.0, 1.0)
    if not gradient:
        return alpha_t, None
    derivatives = []
    for a in (0, 1):
        # d sigma_i / d eps_a (units of E) and d eps_i / d eps_a for i = 1, 2, 3.
        d_sigma = (k * (1.0 if a == 0 else nu), k * (nu if a == 0 else 1.0))
        d_p1 = np.where(on_1, d_sigma[0], 0.0)
        d_p2 = np.where(on_2, d_sigma[1], 0.0)
        d_tension = (d_p1 - nu * d_p2, d_p2 - nu * d_p1, -nu * (d_p1 + d_p2))
        d_principal = (1.0 if a == 0 else 0.0, 0.0 if a == 0 else 1.0, dzz)
        d_extension = tuple(
            np.where(e > 0, d, 0.0) for e, d in zip(principal, d_principal, strict=True)
        )
        d_numerator = sum(
            dt * x + t * dx
            for t, dt, x, dx in zip(tension, d_tension, extension, d_extension, strict=True)
        )
        d_norm = sum(2.0 * x * dx for x, dx in zip(extension, d_extension, strict=True))
        d_alpha = (d_numerator * norm - numerator * d_norm) / safe_norm**2
        derivatives.append(np.where(has_extension & (raw > 0) & (raw < 1), d_alpha, 0.0))
    c, s = direction[..., 0], direction[..., 1]
    d1, d2 = derivatives
    weight_gradient = np.stack(
        [d1 * c * c + d2 * s * s, d1 * s * s + d2 * c * c, (d1 - d2) * c * s], axis=-1
    )
    return alpha_t, weight_gradient


def _equivalent_strain_gradient(principal, eps_eq, poisson_ratio) -> np.ndarray:
    """Return ``d eps_eq / d eps`` (..., 3) in Voigt form (the xy entry for gamma_xy)."""
    eps_1, eps_2, direction = principal
    eps_3 = -poisson_ratio / (1 - poisson_ratio) * (eps_1 + eps_2)
    c, s = direction[..., 0], direction[..., 1]
    p1, p2, p3 = (np.maximum(e, 0.0) for e in (eps_1, eps_2, eps_3))
    dzz = -poisson_ratio / (1 - poisson_ratio)
    # sum_i <eps_i>+ n_i (x) n_i, with n_2 = (-s, c), plus the eps_zz dependence.
    tensor_xx = p1 * c * c + p2 * s * s + p3 * dzz
    tensor_yy = p1 * s * s + p2 * c * c + p3 * dzz
    tensor_xy = (p1 - p2) * c * s
    safe = np.where(eps_eq > 0, eps_eq, 1.0)
    gradient = np.stack([tensor_xx, tensor_yy, tensor_xy], axis=-1) / safe[..., None]
    return np.where((eps_eq > 0)[..., None], gradient, 0.0)


def tension_peak_strain(threshold: float, b: float) -> float:
    """Return the strain ``kappa_p = max(kappa_0, 1 / B_t)`` of the local tensile peak.

    ``sigma = E [(1 - A_t) kappa_0 + A_t kappa exp(-B_t (kappa - kappa_0))]`` grows up to
    ``kappa = 1 / B_t`` (``d sigma / d kappa`` has the sign of ``1 - B_t kappa``): with
    ``B_t kappa_0 >= 1`` the peak is at the threshold, below it the law hardens first.
    """
    return max(threshold, 1.0 / b)


def scaled_tension_damage(
    kappa, threshold: float, a: float, b: float, scale
) -> tuple[np.ndarray, np.ndarray]:
    """Return the tensile damage and ``dD/dkappa`` with the softening stretched.

    The local curve ``sigma_ref(kappa_ref) = E kappa_ref (1 - D_t(kappa_ref))`` keeps its
    stresses while its inelastic strain ``i = kappa_ref D_t`` beyond the peak
    (:func:`tension_peak_strain`, ``kappa_p``, ``i_p = kappa_p D_t(kappa_p)``) is
    multiplied by `scale` (``s >= 1``): the point at ``kappa > kappa_p`` has

        kappa = kappa_ref + (s - 1) (i(kappa_ref) - i_p),   D = (s i - (s - 1) i_p) / kappa,

    so the rising branch and the peak stress are the local law's and the energy of the
    softening branch is ``s`` times the local one (Jirasek and Bauer 2012; OOFEM's
    ``mazarsmodel`` with ``hReft``). With the peak at the threshold (``B_t kappa_0 >= 1``,
    the defaults) ``i_p = 0`` and the whole inelastic strain is stretched; stretching
    the hardening part too would make the element ``s`` times more ductile before its
    peak. ``kappa_ref`` is found by a safeguarded Newton iteration on all points at once.

    Parameters
    ----------
    kappa : numpy.ndarray
        (...) history of the equivalent strain.
    threshold, a, b : float
        ``kappa_0``, ``A_t``, ``B_t``.
    scale : numpy.ndarray or float
        (...) stretch ``s >= 1`` (1: local law).
    """
    kappa = np.asarray(kappa, dtype=float)
    scale = np.broadcast_to(np.asarray(scale, dtype=float), kappa.shape)
    damage, slope = damage_and_slope(kappa, threshold, a, b)
    peak = tension_peak_strain(threshold, b)
    stretched = (scale != 1.0) & (kappa > peak)
    if not stretched.any():
        return damage, slope
    target, s = kappa[stretched], scale[stretched]
    # inelastic strain at the peak (0 when the peak is the threshold: the original form)
    peak_inelastic = peak * float(damage_function(peak, threshold, a, b))
    hardens = peak > threshold
    low, high = np.full_like(target, peak), target.copy()
    reference = target.copy()
    # Each point iterates until its own residual is at round-off; the points still
    # iterating are gathered so that those done cost nothing (a point whose stretch
    # is extreme may take all 100 iterations, all the others about 5).
    active = np.arange(target.size)
    for _ in range(100):
        ref, s_a, target_a = reference[active], s[active], target[active]
        d_ref, d_ref_slope = damage_and_slope(ref, threshold, a, b)
        if hardens:
            residual = ref + (s_a - 1.0) * (ref * d_ref - peak_inelastic) - target_a
        else:
            residual = ref * (1.0 + (s_a - 1.0) * d_ref) - target_a
        going = ~(np.abs(residual) <= 1e-14 * target_a)
        if not going.any():
            break
        active, ref, residual = active[going], ref[going], residual[going]
        s_a, d_ref, d_ref_slope = s_a[going], d_ref[going], d_ref_slope[going]
        low_a = np.where(residual < 0, ref, low[active])
        high_a = np.where(residual > 0, ref, high[active])
        low[active], high[active] = low_a, high_a
        newton = ref - residual / (1.0 + (s_a - 1.0) * (d_ref + ref * d_ref_slope))
        # Keep the iterate inside the bracket (bisection when Newton leaves it).
        inside = (newton >= low_a) & (newton <= high_a)
        reference[active] = np.where(inside, newton, 0.5 * (low_a + high_a))
    d_ref, d_ref_slope = damage_and_slope(reference, threshold, a, b)
    reference_rate = 1.0 / (1.0 + (s - 1.0) * (d_ref + reference * d_ref_slope))
    if hardens:
        value = (s * d_ref * reference - (s - 1.0) * peak_inelastic) / target
    else:
        value = s * d_ref * reference / target
    rate = s * (d_ref_slope * reference + d_ref) * reference_rate / target - value / target
    damage = damage.copy()
    slope = slope.copy()
    damage[stretched] = np.clip(value, 0.0, 1.0)
    slope[stretched] = np.where((value > 0) & (value < 1), rate, 0.0)
    return damage, slope


def update_material(
    strain: np.ndarray,
    state: MaterialState,
    law: MazarsLaw,
    *,
    max_damage: float = 1.0,
    tangent: bool = True,
) -> MaterialUpdate:
    """Return the stress, tangent and trial history for the mechanical `strain`.

    Parameters
    ----------
    strain : numpy.ndarray
        (..., 3) mechanical strains (total minus eigenstrain), Voigt.
    state : MaterialState
        The converged history (arrays of shape ``strain.shape[:-1]``); not modified.
    law : MazarsLaw
        The parameters.
    max_damage : float
        Upper bound of ``D`` (keeps a residual stiffness in structures; 1 in a
        material-point test).
    tangent : bool
        Whether the update gives the material tangent (computed when first read).

    Notes
    -----
    The tangent is ``(1 - D) C - (C eps) (x) dD/deps`` where the damage grows, with
    ``dD/deps = (alpha_t^beta D_t' + alpha_c^beta D_c') d eps_eq / d eps
    + (d alpha_t^beta D_t - d alpha_c^beta D_c) d alpha_t / d eps`` (the second term
    where ``kappa`` stays but the weights change); ``(1 - D) C`` elsewhere. It is
    exact away from the kinks of the law (a principal stress or strain through zero).
    """
    strain = np.asarray(strain, dtype=float)
    stiffness = law.stiffness
    nu = law.poisson_ratio
    k0 = law.damage_threshold
    scale = np.where(np.isnan(state.band_scale), 1.0, state.band_scale)
    principal = principal_strains(strain)
    eps_1, eps_2, _ = principal
    eps_3 = -nu / (1 - nu) * (eps_1 + eps_2)
    eps_eq = np.sqrt(sum(np.maximum(e, 0.0) ** 2 for e in (eps_1, eps_2, eps_3)))
    kappa = np.maximum(state.kappa, eps_eq)
    alpha_t, _ = _tension_weight(strain, nu, gradient=False, principal=principal)
    alpha_c = 1.0 - alpha_t
    weight_t, weight_c = alpha_t**law.beta, alpha_c**law.beta
    history = _history_damage(kappa, scale, law, state.history_damage)
    damage_t, slope_t, damage_c = history.tension, history.tension_slope, history.compression
    candidate = np.minimum(weight_t * damage_t + weight_c * damage_c, max_damage)
    has_extension = eps_eq > 0
    candidate = np.where(has_extension, candidate, 0.0)
    damage = np.maximum(state.damage, candidate)
    effective_stress = np.einsum("...j,ij->...i", strain, stiffness)
    stress = (1.0 - damage)[..., None] * effective_stress
    # Damage grows (the tangent softens) where the formula, not the history, sets D.
    growing = (candidate > state.damage) & (candidate < max_damage)
    kappa_grows = (eps_eq > state.kappa) & (eps_eq > k0)
    loading = growing & kappa_grows

    def material_tangent():
        matrix = (1.0 - damage)[..., None, None] * stiffness
        # The softening part only where D grows (few points): work on that subset.
        where = np.nonzero(growing)
        sub = tuple(part[where] for part in principal)
        sub_alpha_t, alpha_gradient = _tension_weight(
            strain[where], nu, gradient=True, principal=sub
        )
        sub_alpha_c = 1.0 - sub_alpha_t
        slope = sub_alpha_t**law.beta * slope_t[where] + sub_alpha_c**law.beta * (
            damage_function_derivative(kappa[where], k0, law.compression_a, law.compression_b)
        )
        # d(alpha^beta)/d alpha_t, with alpha_c = 1 - alpha_t (zero at alpha = 0).
        beta = law.beta
        d_weight_t = np.where(sub_alpha_t > 0, beta * sub_alpha_t ** (beta - 1.0), 0.0)
        d_weight_c = np.where(sub_alpha_c > 0, beta * sub_alpha_c ** (beta - 1.0), 0.0)
        weight_slope = d_weight_t * damage_t[where] - d_weight_c * damage_c[where]
        gradient = (
            np.where(kappa_grows[where], slope, 0.0)[:, None]
            * _equivalent_strain_gradient(sub, eps_eq[where], nu)
            + weight_slope[:, None] * alpha_gradient
        )
        matrix[where] -= effective_stress[where][:, :, None] * gradient[:, None, :]
        return matrix

    new_state = MaterialState(
        kappa=kappa, damage=damage, band_scale=state.band_scale, history_damage=history
    )
    return MaterialUpdate(
        stress=stress,
        state=new_state,
        equivalent_strain=eps_eq,
        loading=loading,
        tangent_of=material_tangent if tangent else None,
    )


def _history_damage(kappa, scale, law: MazarsLaw, known: HistoryDamage | None) -> HistoryDamage:
    """Return ``D_t``, ``dD_t/dkappa`` and ``D_c`` at `kappa`, reusing `known` where it can.

    Only the points whose ``kappa`` or ``scale`` differ from `known`'s are computed (the
    stretched tension damage is a Newton solve per point, the dearest part of an update).
    """
    k0, a_t, b_t = law.damage_threshold, law.tension_a, law.tension_b
    a_c, b_c = law.compression_a, law.compression_b
    if known is None or known.kappa.shape != kappa.shape:
        tension, slope = scaled_tension_damage(kappa, k0, a_t, b_t, scale)
        compression = damage_function(kappa, k0, a_c, b_c)
        return HistoryDamage(kappa, scale, tension, slope, compression)
    fresh = (known.kappa != kappa) | (known.scale != scale)
    tension, slope = known.tension.copy(), known.tension_slope.copy()
    compression = known.compression.copy()
    if fresh.any():
        tension[fresh], slope[fresh] = scaled_tension_damage(
            kappa[fresh], k0, a_t, b_t, scale[fresh]
        )
        compression[fresh] = damage_function(kappa[fresh], k0, a_c, b_c)
    return HistoryDamage(kappa, scale, tension, slope, compression)


def uniaxial_tension_stress(strain, law: MazarsLaw) -> np.ndarray:
    """Return the closed-form stress (Pa) of a monotonic uniaxial tension to `strain`.

    In uniaxial tension ``alpha_t = 1`` and ``kappa = eps``:
    ``sigma = E eps (1 - D_t(eps))``, i.e.
    ``E [(1 - A_t) kappa_0 + A_t eps exp(-B_t (eps - kappa_0))]`` beyond ``kappa_0``.

    >>> law = MazarsLaw(34e9, 0.2)  # kappa_0 = 1e-4: the peak stress is E kappa_0
    >>> uniaxial_tension_stress([5e-5, 1e-4, 2e-4], law).round(-3).tolist()
    [1700000.0, 3400000.0, 2502000.0]
    """
    strain = np.asarray(strain, dtype=float)
    damage = damage_function(strain, law.damage_threshold, law.tension_a, law.tension_b)
    return law.young_modulus * strain * (1.0 - damage)


def uniaxial_compression_stress(strain, law: MazarsLaw) -> np.ndarray:
    """Return the closed-form stress (Pa, negative) of a uniaxial compression to `strain` < 0.

    The lateral strains ``-nu eps`` are the only positive ones, so ``alpha_c = 1`` and
    ``kappa = sqrt(2) nu |eps|``: ``sigma = E eps (1 - D_c(sqrt(2) nu |eps|))``.
    """
    strain = np.asarray(strain, dtype=float)
    kappa = np.maximum(np.sqrt(2.0) * law.poisson_ratio * np.abs(strain), law.damage_threshold)
    damage = damage_function(kappa, law.damage_threshold, law.compression_a, law.compression_b)
    return law.young_modulus * strain * (1.0 - damage)


def scaled_tension_curve(reference_strain, law: MazarsLaw, scale: float):
    """Return ``(strain, stress)`` of uniaxial tension with the softening stretched.

    Parametric closed form of :func:`scaled_tension_damage`: at each local strain
    ``kappa_ref`` (the `reference_strain`), the stress is the local one and the strain is
    ``kappa_ref + (s - 1) (i(kappa_ref) - i_p)`` beyond the peak, ``kappa_ref`` before it.
    """
    reference = np.asarray(reference_strain, dtype=float)
    threshold, a, b = law.damage_threshold, law.tension_a, law.tension_b
    damage = damage_function(reference, threshold, a, b)
    peak = tension_peak_strain(threshold, b)
    if peak > threshold:
        inelastic = reference * damage - peak * float(damage_function(peak, threshold, a, b))
        strain = reference + (scale - 1.0) * np.where(reference > peak, inelastic, 0.0)
    else:
        strain = reference * (1.0 + (scale - 1.0) * damage)
    return strain, law.young_modulus * reference * (1.0 - damage)


def tension_plateau_stress(law: MazarsLaw) -> float:
    """Return the residual tensile stress ``(1 - A_t) E kappa_0`` (Pa) at large strain."""
    return (1.0 - law.tension_a) * law.young_modulus * law.damage_threshold
