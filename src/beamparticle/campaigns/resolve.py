"""A campaign file resolved: every case of every model a validated study config.

:func:`load_campaign` reads and validates the campaign file
(:class:`~beamparticle.campaigns.schema.CampaignFile`), loads the base study of each
model, applies each case's overrides (the case's own, then its ``models.<model>``
ones), with ``--quick`` the ``[quick]`` overrides, and validates every case x model
config before anything runs. Every problem is one
:class:`~beamparticle.errors.InputError` naming the key.

The configs kept are those given to :func:`beamparticle.study.run_study`: with
``--quick`` and ``study_quick`` the study's own quick transform is applied by the run
(its ``summary.json`` then says ``quick``), and :meth:`Campaign.as_run` gives the
config as run.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from beamparticle.campaigns.overrides import apply_overrides, dotted_overrides, section_present
from beamparticle.campaigns.realization import config_as_run
from beamparticle.campaigns.schema import MODELS_KEY, CampaignFile
from beamparticle.errors import InputError
from beamparticle.info import source_digest
from beamparticle.sections import format_validation_error
from beamparticle.study import load_study, parse_study
from beamparticle.version import __version__

__all__ = ["ModelSetup", "Campaign", "load_campaign", "read_toml"]


def read_toml(path: Path, what: str) -> dict[str, Any]:
    """Return the parsed TOML file `path`; an InputError naming it if it cannot be read."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise InputError(f"cannot read {what}: {error.strerror}", key=str(path)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"not valid TOML: {error}", key=str(path)) from None


@dataclass(frozen=True)
class ModelSetup:
    """One model of a resolved campaign.

    Attributes
    ----------
    name : str
        The model's name in the campaign file.
    study : str
        The registered study of its base.
    seeds : tuple of int
        The seeds of its realizations (``seed0 ... seed0 + n - 1``).
    realization_files : str
        ``"all"``: every realization writes all its files; ``"first"``: the first seed's
        only, the others their tables (``output.files = "tables"``).
    """

    name: str
    study: str
    seeds: tuple[int, ...]
    realization_files: str = "all"

    @property
    def realizations(self) -> int:
        return len(self.seeds)


@dataclass(frozen=True)
class Campaign:
    """A validated campaign: its file, models and the config of every case x model.

    Attributes
    ----------
    source : Path
        The campaign file.
    file : CampaignFile
        Its validated content.
    quick : bool
        Whether this is the ``--quick`` version.
    models : tuple of ModelSetup
        The models, in file order.
    cases : tuple of str
        The case names, in file order.
    configs : tuple of tuple of BaseModel
        ``configs[i][j]`` is the study config of case ``i`` and model ``j``, given to
        :func:`~beamparticle.study.run_study` (its seed is set per realization).
    coarse : Campaign or None
        The ``--quick`` version the calibration starts from (``[calibration] start =
        "quick"``, full runs only), else None.
    """

    source: Path
    file: CampaignFile
    quick: bool
    models: tuple[ModelSetup, ...]
    cases: tuple[str, ...]
    configs: tuple[tuple[BaseModel, ...], ...]
    coarse: Campaign | None = None

    def model(self, name: str) -> ModelSetup:
        """Return the model `name`."""
        return next(m for m in self.models if m.name == name)

    def config(self, case: str, model: str) -> BaseModel:
        """Return the config of `case` and `model` (as given to run_study)."""
        return self.configs[self.cases.index(case)][[m.name for m in self.models].index(model)]

    @property
    def calibration_steps(self) -> int:
        """Secant steps of the calibration (``[quick] calibration_max_iterations`` caps it)."""
        steps = self.file.calibration.max_iterations if self.file.calibration else 0
        cap = self.file.quick.calibration_max_iterations
        return min(steps, cap) if self.quick and cap is not None else steps

    @property
    def calibrated_models(self) -> tuple[str, ...]:
        """The models calibrated (``[quick] calibrated_models`` chooses with --quick)."""
        section = self.file.calibration
        if section is None:
            return ()
        chosen = self.file.quick.calibrated_models
        if self.quick and chosen is not None:
            return tuple(m for m in section.models if m in chosen)
        return tuple(section.models)

    @property
    def study_quick(self) -> bool:
        """Whether the runs apply their study's quick transform."""
        return self.quick and self.file.quick.study_quick

    def as_run(self, config: BaseModel) -> BaseModel:
        """Return `config` as its run computes it (after the study's quick transform)."""
        return config_as_run(config, self.study_quick)

    def resolved(self) -> dict[str, Any]:
        """The campaign as JSON data: what a resumed campaign must match.

        Holds the file's settings and every case x model config as run (without its
        seed), so that a change of the file, of a base study or of ``--quick`` shows,
        and the package's version and source digest
        (:func:`~beamparticle.info.source_digest`): realizations and shared stages
        computed by other code do not belong to it either.
        """
        configs = {}
        for case in self.cases:
            configs[case] = {}
            for model in self.models:
                dump = self.as_run(self.config(case, model.name)).model_dump(mode="json")
                dump.pop("seed", None)
                configs[case][model.name] = dump
        settings = self.file.model_dump(mode="json", exclude={"models", "cases"})
        data = {
            "code": {"beamparticle": __version__, "source": source_digest()},
            "quick": self.quick,
            "settings": settings,
            "seeds": {m.name: list(m.seeds) for m in self.models},
            "configs": configs,
        }
        return json.loads(json.dumps(data))


def _validated_file(data: dict[str, Any], source: str) -> CampaignFile:
    try:
        return CampaignFile.model_validate(data)
    except ValidationError as error:
        raise InputError(format_validation_error(error, source)) from None


def _base_study(entry, name: str, folder: Path, source: str) -> BaseModel:
    """The validated base study of the model `name`; an error names the campaign file,
    the model and the study file."""
    where = f"{source}: models.{name}.base"
    if not isinstance(entry.base, str):
        return parse_study(dict(entry.base), source=where)
    path = folder / entry.base
    try:
        return load_study(path)
    except InputError as error:
        message = str(error)
        if not message.startswith(str(path)):
            message = f"{path}: {message}"
        raise InputError(f"{where}: {message}") from None


def _check_adjusted_keys(file: CampaignFile, bases: dict[str, BaseModel], source: str) -> None:
    """Every key a calibration scales is a positive number of its model's base study."""
    if file.calibration is None:
        return
    for model, adjustments in file.calibration.models.items():
        for target, adjustment in adjustments.items():
            for key in (adjustment.key, *adjustment.scaled_with):
                value: Any = bases[model]
                for part in key.split("."):
                    value = getattr(value, part, None)
                # a scaled integer (failure.teeth) would fail at the first evaluation
                if not isinstance(value, float) or not value > 0:
                    raise InputError(
                        f"expected a positive number of the {bases[model].study} study, not "
                        f"an integer nor an unset key (a calibration scales it by any "
                        f"factor), got {key!r} = {value!r}",
                        key=f"{source}: calibration.models.{model}.{target}",
                    )


def _calibrated_keys(file: CampaignFile, model: str) -> set[str]:
    if file.calibration is None or model not in file.calibration.models:
        return set()
    return {
        key
        for adjustment in file.calibration.models[model].values()
        for key in (adjustment.key, *adjustment.scaled_with)
    }


def _case_config(
    file: CampaignFile, base: BaseModel, case: str, model: str, *, quick: bool, source: str
) -> BaseModel:
    """The config of `case` for `model`: base, case overrides, then quick ones."""
    table = file.cases[case]
    dumped = base.model_dump()
    where = f"cases.{case}"
    common = {k: v for k, v in table.items() if k != MODELS_KEY}
    overrides = dotted_overrides(common, dumped, where=where)
    own = table.get(MODELS_KEY, {}).get(model, {})
    overrides.update(dotted_overrides(own, dumped, where=f"{where}.{MODELS_KEY}.{model}"))
    clash = sorted(_calibrated_keys(file, model) & set(overrides))
    if clash:
        raise InputError(
            "adjusted by the calibration: a case may not set it", key=f"{where}.{clash[0]}"
        )
    config = apply_overrides(base, overrides, where=f"{source}: {where} (model {model})")
    if not quick:
        return config
    quick_table = file.quick.overrides
    quick_common = {k: v for k, v in quick_table.items() if k != MODELS_KEY}
    quick_own = quick_table.get(MODELS_KEY, {}).get(model, {})
    dumped = config.model_dump()
    quick_overrides = {
        **dotted_overrides(quick_common, dumped, where="quick.overrides"),
        **dotted_overrides(quick_own, dumped, where=f"quick.overrides.{MODELS_KEY}.{model}"),
    }
    present = {k: v for k, v in quick_overrides.items() if section_present(config, k)}
    return apply_overrides(
        config, present, where=f"{source}: quick.overrides, {where} (model {model})"
    )


def _check_tables_only(base, name: str, source: str) -> None:
    """A model whose meshes after the first write tables only has ``output.files``."""
    output = getattr(base, "output", None)
    if "files" not in getattr(type(output), "model_fields", {}):
        raise InputError(
            f"expected 'all' (the {base.study} study has no output.files to write its "
            "tables only), got 'first'",
            key=f"{source}: models.{name}.realization_files",
        )


def load_campaign(path: str | Path, *, quick: bool = False) -> Campaign:
    """Read, resolve and validate the campaign file at `path`.

    With `quick` the ``[quick]`` settings apply. Every case x model config is
    validated (and, with `quick`, its study's quick version too); any problem raises
    an :class:`~beamparticle.errors.InputError` naming the key.
    """
    path = Path(path)
    source = str(path)
    file = _validated_file(read_toml(path, "campaign file"), source)
    bases = {
        name: _base_study(entry, name, path.parent, source) for name, entry in file.models.items()
    }
    _check_adjusted_keys(file, bases, source)
    models = []
    for name, entry in file.models.items():
        count = entry.realizations or file.realizations
        if quick and file.quick.realizations is not None:
            count = min(count, file.quick.realizations)
        seeds = tuple(range(file.seed0, file.seed0 + count))
        models.append(ModelSetup(name, bases[name].study, seeds, entry.realization_files))
        if entry.realization_files == "first":
            _check_tables_only(bases[name], name, source)
    configs = tuple(
        tuple(
            _case_config(file, bases[m.name], case, m.name, quick=quick, source=source)
            for m in models
        )
        for case in file.cases
    )
    coarse = None
    if not quick and file.calibration is not None and file.calibration.start == "quick":
        coarse = load_campaign(path, quick=True)
    campaign = Campaign(path, file, quick, tuple(models), tuple(file.cases), configs, coarse)
    for row in configs:
        for config in row:
            try:
                campaign.as_run(config)
            except ValidationError as error:
                raise InputError(format_validation_error(error, f"{source}: --quick")) from None
    return campaign
