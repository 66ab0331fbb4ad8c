"""The campaign file: pydantic models of its tables, every unknown key an error.

A campaign file is TOML::

    realizations = 10            # random meshes: seeds seed0 ... seed0 + n - 1
    seed0 = 1
    reference_case = "plain"     # ratios of cases.csv are to this case (default: first)

    [models.lattice]             # one base study per model
    base = "three_point_bending.toml"   # a study file, relative to this file ...
    [models.fe]
    base = "mazars_bending.toml"
    realizations = 1             # ... and, per model, its own number of realizations

    [cases.plain]                # named cases: overrides of every model's base study,
    [cases.notched.specimen]     # with the keys of a study file
    notch_depth = 0.05
    [cases.notched.models.fe.loading]   # overrides of one model only
    control = "crack_opening"

    [calibration]                # optional: see :mod:`beamparticle.campaigns.calibration`
    [quick]                      # optional: what --quick changes
    [report]                     # optional: statements checked in a Markdown report

The cases are kept as tables here; :mod:`beamparticle.campaigns.resolve` applies them to
the base studies and validates every case and model before anything runs.
"""

from __future__ import annotations

import re
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from beamparticle.campaigns.quantities import QUANTITIES
from beamparticle.errors import invalid
from beamparticle.sections import Section

__all__ = [
    "ModelEntry",
    "Adjustment",
    "CalibrationSection",
    "QuickSection",
    "Statement",
    "ReportSection",
    "CampaignFile",
    "MODELS_KEY",
]

#: the key of a case (or of ``[quick.overrides]``) that holds per-model overrides
MODELS_KEY = "models"

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")


def _check_names(names, key: str) -> None:
    for name in names:
        if not _NAME.match(name):
            raise invalid(f"{key}.{name}", "a name of letters, digits, '_' or '-'", name)


def _check_quantity(name: str, key: str) -> None:
    if name not in QUANTITIES:
        raise invalid(key, f"one of {', '.join(QUANTITIES)}", name)


class ModelEntry(Section):
    """One model of the campaign: its base study and its number of realizations.

    ``base`` is the path of a study file (relative to the campaign file) or an inline
    study table (with its ``study = "..."``). ``realizations`` replaces the campaign's
    (1 for a deterministic model). ``realization_files = "first"`` writes the VTU
    snapshots, figures and drying files of the first mesh of each case (and of each
    calibration evaluation) only, the others writing their tables (``output.files =
    "tables"``, a key of the lattice bending study); ``"all"`` (the default) writes
    everything for every mesh.
    """

    base: str | dict[str, Any]
    realizations: int | None = Field(None, ge=1, le=100_000)
    realization_files: Literal["all", "first"] = "all"


class Adjustment(Section):
    """A study key a calibration scales to meet one target.

    The key and the keys of ``scaled_with`` are multiplied by the same factor, so that
    their ratios are kept (``failure.critical_rotation`` with
    ``failure.critical_strain``).
    """

    key: str = Field(min_length=1)
    scaled_with: tuple[str, ...] = Field((), strict=False)  # a TOML array is a list


class CalibrationSection(Section):
    """Calibration of models on one case: targets met by scaling study keys.

    ``targets`` maps a quantity name (``peak_force``, ``displacement_at_peak``, ...) to
    its value in SI units; ``models`` maps a model to the key adjusted for each of the
    targets it is calibrated on: all of them, or some (the Mazars model meets the peak
    force by its threshold; its displacement at the peak is then a result). The mean
    over the realizations must meet each of a model's targets within ``tolerance``
    (relative).

    ``start = "quick"`` starts each model's search from the calibration of the
    campaign's ``--quick`` version (its coarser meshes and fewer realizations, run
    first, in ``calibration/<model>/quick/``), with the Jacobian that search ended
    with: the full search then needs no finite-difference evaluations, and often no
    more than one or two evaluations. ``"base"`` (the default) starts from the base
    study's values. The calibrated values are always those the full search meets the
    targets with.
    """

    case: str
    targets: dict[str, float] = Field(min_length=1)
    tolerance: float = Field(0.02, gt=0, lt=1)
    max_iterations: int = Field(10, ge=1, le=100)
    start: Literal["base", "quick"] = "base"
    models: dict[str, dict[str, Adjustment]] = Field(min_length=1)

    @model_validator(mode="after")
    def _targets_and_keys(self) -> CalibrationSection:
        for name, value in self.targets.items():
            _check_quantity(name, f"targets.{name}")
            if not value > 0:
                raise invalid(f"targets.{name}", "a positive value", value)
        for model, adjustments in self.models.items():
            unknown = sorted(set(adjustments) - set(self.targets))
            if unknown or not adjustments:
                raise invalid(
                    f"models.{model}",
                    f"an adjusted key for one or more of the targets ({', '.join(self.targets)})",
                    sorted(adjustments),
                )
            keys = [k for a in adjustments.values() for k in (a.key, *a.scaled_with)]
            if len(set(keys)) != len(keys):
                raise invalid(f"models.{model}", "each key adjusted once", keys)
        return self


class QuickSection(Section):
    """What ``--quick`` changes besides each study's own quick version.

    ``realizations`` caps the realizations of every model,
    ``calibration_max_iterations`` the secant steps of the calibration, and
    ``calibrated_models`` names the models calibrated (default: all); ``study_quick``
    applies each study's quick transform (coarser cells, elements and drying mesh);
    ``overrides``
    (study keys, and per model under ``models``) change only the sections a case
    already has: a quick drying duration does not add a drying to an undried case.
    """

    realizations: int | None = Field(None, ge=1)
    calibration_max_iterations: int | None = Field(None, ge=1)
    calibrated_models: tuple[str, ...] | None = Field(None, strict=False)
    study_quick: bool = True
    overrides: dict[str, Any] = Field(default_factory=dict)


StatementKind = Literal["value", "ratio", "lower", "higher", "no_difference", "models_agree"]


class Statement(Section):
    """A statement of a reference to check against the campaign's numbers.

    ``value``: the mean of `quantity` on `case` against `value`. ``ratio``: the
    per-seed ratio `case` / `against` against `value`. ``lower`` / ``higher``: that
    ratio's interval below / above 1. ``no_difference``: its interval contains 1.
    ``models_agree``: the ratio of the two `models` agree. `tolerance` widens `value`
    to ``value (1 -+ tolerance)``.
    """

    text: str = Field(min_length=1)
    kind: StatementKind
    quantity: str = "peak_force"
    case: str
    against: str | None = None
    value: float | None = None
    tolerance: float = Field(0.0, ge=0, lt=1)
    models: tuple[str, ...] | None = Field(None, strict=False)

    @model_validator(mode="after")
    def _fields_of_the_kind(self) -> Statement:
        _check_quantity(self.quantity, "quantity")
        if self.kind != "value" and self.against is None:
            raise invalid("against", f"the case to compare with (kind {self.kind!r})", None)
        if self.kind in ("value", "ratio") and self.value is None:
            raise invalid("value", f"the reference value (kind {self.kind!r})", None)
        if self.kind == "models_agree" and (self.models is None or len(self.models) != 2):
            raise invalid("models", "two models (kind 'models_agree')", self.models)
        return self


class ReportSection(Section):
    """The Markdown report of the campaign: its file name, title and statements."""

    file: str = Field("report.md", pattern=r"^[A-Za-z0-9_.-]+\.md$")
    title: str = "Campaign report"
    statements: list[Statement] = Field(default_factory=list)


class CampaignFile(Section):
    """The top level of a campaign file (see the module docstring)."""

    description: str = ""
    realizations: int = Field(ge=1, le=100_000)
    seed0: int = Field(1, ge=0)
    reference_case: str | None = None
    models: dict[str, ModelEntry] = Field(min_length=1)
    cases: dict[str, dict[str, Any]] = Field(min_length=1)
    calibration: CalibrationSection | None = None
    quick: QuickSection = Field(default_factory=QuickSection)
    report: ReportSection | None = None

    @field_validator("models", "cases")
    @classmethod
    def _names(cls, value: dict, info) -> dict:
        _check_names(value, info.field_name)
        return value

    @model_validator(mode="after")
    def _references_exist(self) -> CampaignFile:
        cases, models = list(self.cases), list(self.models)
        _member(self.reference_case, cases, "reference_case")
        for case, table in self.cases.items():
            _check_per_model(table, models, f"cases.{case}")
        _check_per_model(self.quick.overrides, models, "quick.overrides")
        if self.calibration is not None:
            _member(self.calibration.case, cases, "calibration.case")
            for model in self.calibration.models:
                _member(model, models, f"calibration.models.{model}")
        calibrated = list(self.calibration.models) if self.calibration else []
        for model in self.quick.calibrated_models or ():
            _member(model, calibrated, "quick.calibrated_models")
        for k, statement in enumerate(self.report.statements if self.report else []):
            key = f"report.statements.{k}"
            _member(statement.case, cases, f"{key}.case")
            _member(statement.against, cases, f"{key}.against")
            for model in statement.models or ():
                _member(model, models, f"{key}.models")
        return self

    @property
    def reference(self) -> str:
        """The reference case of the ratios (the first case unless named)."""
        return self.reference_case or next(iter(self.cases))


def _member(name: str | None, names: list[str], key: str) -> None:
    if name is not None and name not in names:
        raise invalid(key, f"one of {', '.join(names)}", name)


def _check_per_model(table: dict, models: list[str], key: str) -> None:
    """The ``models`` sub-table of a case holds tables of models that exist."""
    per_model = table.get(MODELS_KEY, {})
    if not isinstance(per_model, dict):
        raise invalid(f"{key}.{MODELS_KEY}", "a table of models", per_model)
    for model, overrides in per_model.items():
        _member(model, models, f"{key}.{MODELS_KEY}.{model}")
        if not isinstance(overrides, dict):
            raise invalid(f"{key}.{MODELS_KEY}.{model}", "a table of overrides", overrides)
