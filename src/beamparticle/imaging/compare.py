"""Two crack-cell samples side by side: their Weibull fits and a two-sample test.

Each sample is the equivalent radii (m) of the closed regions of a cracked surface,
photographed or simulated (``regions.csv`` of ``analyze-image`` or of a
``surface_cracking`` run). The comparison fits a Weibull law to each
(:func:`~beamparticle.imaging.statistics.fit_weibull`, with its intervals) and tests
whether both come from one distribution with the two-sample Kolmogorov-Smirnov test
(``scipy.stats.ks_2samp``, exact for small samples, no law assumed): the two are
*distinguishable* at level ``alpha`` (default 5 %) when its p-value is below it.
Under the null hypothesis (one law) the test says so wrongly at most at the rate
``alpha`` (less for small samples, where the exact test is conservative).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from beamparticle.imaging.statistics import WeibullFit, fit_weibull

__all__ = ["CrackComparison", "compare_radii", "LEVEL"]

#: default level of the two-sample test
LEVEL = 0.05


@dataclass(frozen=True)
class CrackComparison:
    """The two samples (``radii``, m), their Weibull ``fits``, their ``labels``, the KS
    statistic and p-value of the two-sample test and its ``level``."""

    radii: tuple[np.ndarray, np.ndarray]
    fits: tuple[WeibullFit, WeibullFit]
    labels: tuple[str, str]
    ks_statistic: float
    ks_pvalue: float
    level: float = LEVEL

    @property
    def distinguishable(self) -> bool:
        """Whether the test rejects one common distribution at `level`."""
        return bool(self.ks_pvalue < self.level)

    @property
    def verdict(self) -> str:
        what = "distinguishable" if self.distinguishable else "not distinguishable"
        return (
            f"the two radius distributions are {what} at {self.level:.0%} "
            f"(two-sample KS: D = {self.ks_statistic:.3g}, p = {self.ks_pvalue:.3g})"
        )

    def results(self) -> dict:
        """The key numbers, as under ``results`` in the command's ``summary.json``."""
        samples = {}
        for name, label, radii, fit in zip(
            ("a", "b"), self.labels, self.radii, self.fits, strict=True
        ):
            samples[name] = {
                "source": label,
                "n_regions": int(radii.size),
                "mean_equivalent_radius_m": float(radii.mean()),
                "weibull_shape": fit.shape,
                "weibull_shape_interval": list(fit.shape_interval),
                "weibull_scale_m": fit.scale,
                "weibull_scale_interval_m": list(fit.scale_interval),
                "weibull_confidence": fit.confidence,
            }
        return {
            **samples,
            "ks_statistic": self.ks_statistic,
            "ks_pvalue": self.ks_pvalue,
            "level": self.level,
            "distinguishable": self.distinguishable,
            "verdict": self.verdict,
        }

    def save_figure(self, path: str | Path) -> Path:
        """Draw both histograms and both CDFs (empirical and Weibull) on one figure."""
        from beamparticle.io.figures import pyplot, save_figure

        figure, (hist, cdf) = pyplot().subplots(1, 2, figsize=(10.0, 4.0), layout="constrained")
        top = max(r.max() for r in self.radii) * 1.15e3
        bins = np.linspace(0.0, top, 30)
        grid = np.linspace(0.0, top, 400)
        for k, (label, radii, fit) in enumerate(
            zip(self.labels, self.radii, self.fits, strict=True)
        ):
            colour = f"C{k}"
            r_mm = np.sort(radii) * 1e3
            text = (
                f"{label}: n = {radii.size}, shape {fit.shape:.3g} "
                f"[{fit.shape_interval[0]:.3g}, {fit.shape_interval[1]:.3g}], "
                f"scale {fit.scale * 1e3:.3g} mm "
                f"[{fit.scale_interval[0] * 1e3:.3g}, {fit.scale_interval[1] * 1e3:.3g}]"
            )
            hist.hist(r_mm, bins=bins, density=True, alpha=0.4, color=colour, label=text)
            hist.plot(grid, fit.pdf(grid * 1e-3) * 1e-3, color=colour)
            probability = np.arange(1, r_mm.size + 1) / r_mm.size
            cdf.step(r_mm, probability, where="post", color=colour, label=f"{label} (empirical)")
            cdf.plot(grid, fit.cdf(grid * 1e-3), "--", color=colour, label=f"{label} (Weibull)")
        hist.set_xlabel("equivalent radius (mm)")
        hist.set_ylabel("probability density (1/mm)")
        hist.legend(fontsize=6, loc="upper right")
        cdf.set_xlabel("equivalent radius (mm)")
        cdf.set_ylabel("cumulative probability")
        cdf.set_ylim(0, 1.02)
        cdf.legend(fontsize=7, loc="lower right")
        cdf.set_title(self.verdict, fontsize=7)
        return save_figure(figure, path)


def compare_radii(
    radii_a,
    radii_b,
    *,
    labels: tuple[str, str] = ("A", "B"),
    level: float = LEVEL,
    confidence: float = 0.95,
    ks_samples: int = 0,
    rng: np.random.Generator | None = None,
) -> CrackComparison:
    """Return the comparison of two samples of equivalent radii (m).

    `ks_samples` is the Monte Carlo resolution of each fit's own KS p-value (0: none;
    the two-sample test needs none).

    >>> from scipy import stats
    >>> a = stats.weibull_min.rvs(4.0, scale=2e-3, size=200, random_state=1)
    >>> b = stats.weibull_min.rvs(8.0, scale=2e-3, size=200, random_state=2)
    >>> compare_radii(a, b).distinguishable, compare_radii(a, a[::-1]).distinguishable
    (True, False)
    """
    a = np.asarray(radii_a, dtype=float).ravel()
    b = np.asarray(radii_b, dtype=float).ravel()
    fits = tuple(
        fit_weibull(x, confidence=confidence, ks_samples=ks_samples, rng=rng) for x in (a, b)
    )
    test = stats.ks_2samp(a, b)
    return CrackComparison(
        (a, b), fits, tuple(labels), float(test.statistic), float(test.pvalue), level
    )
