"""Statistics of region sizes: two-parameter Weibull fit, its intervals and goodness of fit.

The equivalent radii ``r`` of the regions are fitted by the Weibull law of location 0,
``F(r) = 1 - exp(-(r / scale)^shape)``, by maximum likelihood
(``scipy.stats.weibull_min.fit(r, floc=0)``). Confidence intervals come from a
strategy object: :class:`ObservedInformation` (Wald intervals on the log-parameters
from the observed Fisher information; instant) or :class:`Bootstrap` (percentile
intervals over resamples; ``scipy.stats.bootstrap``). The Kolmogorov-Smirnov
statistic measures the fit; its p-value is computed by Monte Carlo under the fitted
law with the parameters re-estimated on every sample
(``scipy.stats.goodness_of_fit``), since the classical KS p-value assumes known
parameters and is then far too large.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from beamparticle.errors import InputError

__all__ = [
    "MIN_SAMPLE",
    "WeibullFit",
    "ObservedInformation",
    "Bootstrap",
    "fit_weibull",
    "weibull_observed_information",
    "EmpiricalDistribution",
    "empirical_distribution",
]

#: fewest values for which a two-parameter fit with intervals is meaningful
MIN_SAMPLE = 3


def weibull_observed_information(values: np.ndarray, shape: float, scale: float) -> np.ndarray:
    """Return the 2 x 2 observed information (minus the Hessian of the log-likelihood).

    In the parameters ``(shape, scale)`` at the given point, for the Weibull law of
    location 0 (Meeker and Escobar, Statistical Methods for Reliability Data, 1998,
    ch. 8). With ``z = (x / scale)^shape`` and ``l = ln(x / scale)``::

        -d2L/dshape2       = n / shape^2 + sum z l^2
        -d2L/dshape dscale = (n - sum z - shape sum z l) / scale
        -d2L/dscale2       = shape (-n + (shape + 1) sum z) / scale^2
    """
    x = np.asarray(values, dtype=float)
    n = x.size
    log_ratio = np.log(x / scale)
    z = np.exp(shape * log_ratio)
    sum_z = z.sum()
    sum_zl = np.sum(z * log_ratio)
    sum_zl2 = np.sum(z * log_ratio**2)
    shape_shape = n / shape**2 + sum_zl2
    shape_scale = (n - sum_z - shape * sum_zl) / scale
    scale_scale = shape * (-n + (shape + 1) * sum_z) / scale**2
    return np.array([[shape_shape, shape_scale], [shape_scale, scale_scale]])


@dataclass(frozen=True)
class ObservedInformation:
    """Wald intervals ``exp(ln p +- z se(ln p))`` from the observed information.

    Working on the log-parameters keeps the intervals positive and closer to the
    nominal coverage at small samples.
    """

    name = "observed_information"

    def intervals(
        self, values: np.ndarray, shape: float, scale: float, *, confidence: float, rng
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        information = weibull_observed_information(values, shape, scale)
        covariance = np.linalg.inv(information)
        log_se = np.sqrt(np.diag(covariance)) / np.array([shape, scale])
        z = stats.norm.ppf(0.5 + confidence / 2)
        factors = np.exp(np.outer(log_se * z, [-1.0, 1.0]))
        (shape_low, shape_high), (scale_low, scale_high) = factors * np.array([[shape], [scale]])
        return (shape_low, shape_high), (scale_low, scale_high)

    def describe(self) -> dict:
        return {"method": self.name}


def _weibull_parameters(sample: np.ndarray, axis: int = -1) -> np.ndarray:
    shape, _, scale = stats.weibull_min.fit(sample, floc=0)
    return np.array([shape, scale])


@dataclass(frozen=True)
class Bootstrap:
    """Bootstrap intervals over `n_resamples` resamples of the values (``scipy.stats.bootstrap``).

    `method` is scipy's: ``"percentile"``, ``"basic"`` or ``"BCa"``. Each resample is
    one maximum-likelihood fit (a few ms).
    """

    n_resamples: int = 999
    method: str = "percentile"
    name = "bootstrap"

    def __post_init__(self) -> None:
        if self.n_resamples < 10:
            raise InputError(
                f"expected at least 10 resamples, got {self.n_resamples}",
                key="bootstrap_samples",
            )
        if self.method not in ("percentile", "basic", "BCa"):
            raise InputError(
                f"expected 'percentile', 'basic' or 'BCa', got {self.method!r}",
                key="bootstrap_method",
            )

    def intervals(
        self, values: np.ndarray, shape: float, scale: float, *, confidence: float, rng
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        with warnings.catch_warnings():
            # a resample of a small sample can repeat one value: scipy warns about the
            # moment-based first guess of the shape; the fit itself is still defined
            warnings.simplefilter("ignore", RuntimeWarning)
            result = stats.bootstrap(
                (values,),
                _weibull_parameters,
                vectorized=False,
                n_resamples=self.n_resamples,
                confidence_level=confidence,
                method=self.method,
                rng=rng,
            )
        low, high = result.confidence_interval
        return (float(low[0]), float(high[0])), (float(low[1]), float(high[1]))

    def describe(self) -> dict:
        return {"method": self.name, "n_resamples": self.n_resamples, "kind": self.method}


@dataclass(frozen=True)
class WeibullFit:
    """A two-parameter Weibull law fitted to `n` values, with intervals and fit statistics.

    ``scale`` and its interval are in the unit of the values (m for radii).
    """

    shape: float
    scale: float
    shape_interval: tuple[float, float]
    scale_interval: tuple[float, float]
    confidence: float
    interval_method: dict = field(default_factory=dict)
    ks_statistic: float = float("nan")
    ks_pvalue: float = float("nan")
    ks_samples: int = 0
    n: int = 0

    @property
    def law(self):
        """The fitted law as a frozen ``scipy.stats.weibull_min``."""
        return stats.weibull_min(self.shape, loc=0.0, scale=self.scale)

    def pdf(self, x: np.ndarray) -> np.ndarray:
        return self.law.pdf(x)

    def cdf(self, x: np.ndarray) -> np.ndarray:
        return self.law.cdf(x)

    @property
    def mean(self) -> float:
        return float(self.law.mean())


def _check_sample(values: np.ndarray) -> np.ndarray:
    x = np.asarray(values, dtype=float).ravel()
    if x.size < MIN_SAMPLE:
        raise InputError(f"expected at least {MIN_SAMPLE} values, got {x.size}", key="values")
    if not np.all(np.isfinite(x)) or np.any(x <= 0):
        raise InputError("expected positive finite values", key="values")
    if np.ptp(x) == 0:
        raise InputError("expected values that are not all equal", key="values")
    return x


def fit_weibull(
    values: np.ndarray,
    *,
    confidence: float = 0.95,
    intervals: ObservedInformation | Bootstrap | None = None,
    ks_samples: int = 199,
    rng: np.random.Generator | None = None,
) -> WeibullFit:
    """Return the maximum-likelihood two-parameter Weibull fit of the positive `values`.

    Parameters
    ----------
    values : ndarray
        the sample, for example equivalent radii (m); at least :data:`MIN_SAMPLE`.
    confidence : float, optional
        level of the confidence intervals (0.95: 95 %).
    intervals : ObservedInformation or Bootstrap, optional
        interval strategy; default :class:`ObservedInformation`.
    ks_samples : int, optional
        Monte Carlo samples for the KS p-value (its resolution is ``1/(ks_samples+1)``);
        0 skips the p-value.
    rng : numpy.random.Generator, optional
        random generator of the bootstrap and of the Monte Carlo p-value.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy import stats
    >>> r = stats.weibull_min.rvs(3.0, scale=2e-3, size=500, random_state=1)
    >>> fit = fit_weibull(r, ks_samples=0)
    >>> bool(fit.shape_interval[0] < 3.0 < fit.shape_interval[1])
    True
    """
    x = _check_sample(values)
    if not 0 < confidence < 1:
        raise InputError(f"expected 0 < confidence < 1, got {confidence}", key="confidence")
    if ks_samples < 0:
        raise InputError(f"expected a non-negative count, got {ks_samples}", key="ks_samples")
    intervals = intervals or ObservedInformation()
    rng = rng if rng is not None else np.random.default_rng(0)
    shape, _, scale = stats.weibull_min.fit(x, floc=0)
    shape_interval, scale_interval = intervals.intervals(
        x, shape, scale, confidence=confidence, rng=rng
    )
    if ks_samples > 0:
        test = stats.goodness_of_fit(
            stats.weibull_min,
            x,
            known_params={"loc": 0.0},
            guessed_params={"c": shape, "scale": scale},  # every sample is near the fit
            statistic="ks",
            n_mc_samples=ks_samples,
            rng=rng,
        )
        ks_statistic, ks_pvalue = float(test.statistic), float(test.pvalue)
    else:
        ks_statistic = float(stats.kstest(x, stats.weibull_min(shape, 0.0, scale).cdf).statistic)
        ks_pvalue = float("nan")
    return WeibullFit(
        shape=float(shape),
        scale=float(scale),
        shape_interval=(float(shape_interval[0]), float(shape_interval[1])),
        scale_interval=(float(scale_interval[0]), float(scale_interval[1])),
        confidence=confidence,
        interval_method=intervals.describe(),
        ks_statistic=ks_statistic,
        ks_pvalue=ks_pvalue,
        ks_samples=ks_samples,
        n=int(x.size),
    )


@dataclass(frozen=True)
class EmpiricalDistribution:
    """Empirical distribution function of a sample, with a pointwise confidence band."""

    values: np.ndarray
    probability: np.ndarray
    low: np.ndarray
    high: np.ndarray
    confidence: float


def empirical_distribution(
    values: np.ndarray, *, confidence: float = 0.95
) -> EmpiricalDistribution:
    """Return the empirical CDF of `values` at its distinct values (``scipy.stats.ecdf``)."""
    x = np.asarray(values, dtype=float).ravel()
    cdf = stats.ecdf(x).cdf
    with warnings.catch_warnings():
        # the band is undefined where the CDF reaches 1; it is then set to [.., 1]
        warnings.simplefilter("ignore", RuntimeWarning)
        band = cdf.confidence_interval(confidence_level=confidence)
    return EmpiricalDistribution(
        values=np.asarray(cdf.quantiles),
        probability=np.asarray(cdf.probabilities),
        low=np.nan_to_num(np.asarray(band.low.probabilities), nan=0.0),
        high=np.nan_to_num(np.asarray(band.high.probabilities), nan=1.0),
        confidence=confidence,
    )
