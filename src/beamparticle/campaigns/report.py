"""The Markdown report of a campaign (``[report]``, e.g. ``reference_study.md``).

Generated from the aggregated numbers only: the calibration, the table of every case
and model, the statements of the reference with our figure and the verdict computed by
:mod:`beamparticle.campaigns.verdicts`, the figures and the failures. It states
nothing the numbers do not show: every verdict is computed, never written.
"""

from __future__ import annotations

from pathlib import Path

from beamparticle.campaigns.aggregate import CampaignStatistics
from beamparticle.campaigns.calibration import ModelCalibration
from beamparticle.campaigns.realization import RealizationOutcome
from beamparticle.campaigns.schema import ReportSection
from beamparticle.campaigns.verdicts import check_statement, format_estimate, format_quantity

__all__ = ["report_text"]

_COLUMNS = ("peak_force", "displacement_at_peak", "work", "ductility")
_HEADINGS = ("peak force", "displacement at peak", "work", "ductility")


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    def line(cells):
        return "| " + " | ".join(c.replace("|", "/") for c in cells) + " |"

    return [line(header), line(["---"] * len(header)), *map(line, rows)]


def _calibration(
    calibrations: tuple[ModelCalibration, ...], case: str | None, uncalibrated: tuple[str, ...]
) -> list[str]:
    if not calibrations and not uncalibrated:
        return []
    rows = []
    for c in calibrations:
        best = c.calibrated
        errors = c.relative_errors(best)
        for k, target in enumerate(c.targets):
            key = c.adjustments[k].key
            rows.append(
                [
                    c.model,
                    target,
                    format_quantity(target, c.target_values[k]),
                    format_quantity(target, best.means[k]),
                    f"{errors[k]:+.2%}",
                    f"{key} = {best.updates[key]:.6g}",
                    f"{len(c.evaluations)}"
                    + (f" (after {len(c.coarse.evaluations)} quick)" if c.coarse else ""),
                    "yes" if c.converged else f"**no** (tolerance {c.tolerance:.0%})",
                ]
            )
    header = ["model", "target", "target value", "mean", "error", "calibrated", "evaluations"]
    return [
        f"## Calibration on case `{case}`",
        "",
        "The mean over the realizations (the same seeds at every evaluation) of the "
        "calibration case, at the calibrated values; every evaluation is in "
        "`calibration.csv`.",
        "",
        *_table([*header, "converged"], rows),
        "",
        *(
            [
                "Not calibrated in this run (`[quick] calibrated_models`): "
                f"{', '.join(uncalibrated)}; they ran with the values of their base study.",
                "",
            ]
            if uncalibrated
            else []
        ),
    ]


def _cases(statistics: CampaignStatistics) -> list[str]:
    rows = []
    for row in statistics.rows:
        ratio = statistics.ratio_to_reference(row, "peak_force")
        rows.append(
            [
                row.case,
                row.model,
                f"{row.n}" + (f" ({len(row.failed_seeds)} failed)" if row.failed_seeds else ""),
                *(format_estimate(q, row.estimate(q)) for q in _COLUMNS),
                format_estimate(None, ratio),
            ]
        )
    header = ["case", "model", "n", *_HEADINGS, f"peak / `{statistics.reference_case}`"]
    return [
        "## Cases",
        "",
        "Mean and 95 % interval (Student t) over the realizations; work to the end of "
        "the curve; ductility = work to the end / work to the peak (1: the test breaks "
        "at its peak). Ratios: mean of the per-seed ratios (realizations paired by seed, "
        "the same random mesh) with its 95 % interval.",
        "",
        *_table(header, rows),
        "",
    ]


def _statements(report: ReportSection, statistics: CampaignStatistics) -> list[str]:
    if not report.statements:
        return []
    rows = []
    for statement in report.statements:
        for verdict in check_statement(statement, statistics):
            rows.append(
                [statement.text, verdict.model, verdict.reference, verdict.ours, verdict.verdict]
            )
    return [
        "## The reference's statements",
        "",
        "Verdicts computed from the numbers: *consistent* if our interval meets the "
        "reference, *reproduced* if the ratio's interval lies wholly on the stated side "
        "of 1, *not reproduced* otherwise (with our figure); models agree if their "
        "intervals overlap.",
        "",
        *_table(["statement", "model", "reference", "ours", "verdict"], rows),
        "",
    ]


def _figures(statistics: CampaignStatistics, patterns: list[Path]) -> list[str]:
    lines = ["## Figures", "", "![mean curves](mean_curves.png)", "", "![peaks](peaks.png)", ""]
    for path in patterns:
        lines += [f"![{path.stem}](patterns/{path.name})", ""]
    return lines


def _failures(failures: list[RealizationOutcome]) -> list[str]:
    if not failures:
        return []
    rows = [
        [f.realization.case, f.realization.model, str(f.realization.seed), f.error]
        for f in failures
    ]
    return ["## Failed realizations", "", *_table(["case", "model", "seed", "error"], rows), ""]


def report_text(
    report: ReportSection,
    statistics: CampaignStatistics,
    calibrations: tuple[ModelCalibration, ...],
    *,
    source: str,
    quick: bool,
    seeds: dict[str, list[int]],
    calibration_case: str | None,
    uncalibrated: tuple[str, ...] = (),
    patterns: list[Path],
    failures: list[RealizationOutcome],
) -> str:
    """Return the Markdown text of the report."""
    realizations = ", ".join(
        f"{model} {len(s)} (seeds {s[0]}-{s[-1]})" if len(s) > 1 else f"{model} 1 (seed {s[0]})"
        for model, s in seeds.items()
    )
    version = "the **quick** version (`--quick`)" if quick else "the full version"
    lines = [
        f"# {report.title}",
        "",
        f"Generated by `beamparticle campaign` from `{source}`, {version}; do not edit. "
        f"Realizations: {realizations}.",
        "",
        *_calibration(calibrations, calibration_case, uncalibrated),
        *_cases(statistics),
        *_statements(report, statistics),
        *_figures(statistics, patterns),
        *_failures(failures),
    ]
    return "\n".join(lines).rstrip() + "\n"
