"""Study files: pydantic models of the TOML sections shared by several studies.

A study file is TOML with a top-level ``study = "<name>"`` and sections such as
``[specimen]``, ``[material]`` and ``[lattice]``. Each study (see
:mod:`beamparticle.studies`) declares its own top-level model built from the sections
defined here, from the parameter sections of the models (``[drying]``) and from its
own. Every model forbids unknown keys, and every value is in SI units (m, s, Pa, N,
kg). The sections convert to the plain dataclasses the models take
(:meth:`SpecimenConfig.to_specimen`); files are read by :func:`beamparticle.study.load_study`.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import BaseModel, Field, model_validator

from beamparticle.errors import FieldError, InputError, invalid
from beamparticle.geometry.specimen import BendingLayout, Specimen
from beamparticle.sections import Section

__all__ = [
    "Section",
    "SpecimenConfig",
    "MaterialConfig",
    "LatticeConfig",
    "FailureConfig",
    "check_failure_law",
    "ContactConfig",
    "SolverConfig",
    "BendingConfig",
    "check_bending_fits",
    "ShrinkageConfig",
    "check_shrinkage_sections",
    "StudyConfig",
]

DryingFace = Literal["bottom", "top", "left", "right"]


class SpecimenConfig(Section):
    """Rectangular specimen ``length x height`` with an optional bottom notch.

    All lengths in m. The notch is a rectangular slot cut from the bottom face, of
    depth ``notch_depth`` and width ``notch_width``, centred at ``notch_position``
    (default: mid-length).
    """

    length: float = Field(0.84, gt=0, description="specimen length along x (m)")
    height: float = Field(0.10, gt=0, description="specimen height along y (m)")
    thickness: float = Field(0.10, gt=0, description="out-of-plane thickness (m)")
    notch_depth: float = Field(0.0, ge=0, description="notch depth from the bottom face (m)")
    notch_width: float = Field(0.002, gt=0, description="notch width (m)")
    notch_position: float | None = Field(
        None, description="x of the notch centre (m); default mid-length"
    )

    @model_validator(mode="after")
    def _notch_inside(self) -> SpecimenConfig:
        if self.notch_depth >= self.height:
            raise invalid(
                "notch_depth", f"a depth smaller than height = {self.height} m", self.notch_depth
            )
        if self.notch_depth > 0:
            x = self.notch_centre
            if not (self.notch_width / 2 < x < self.length - self.notch_width / 2):
                raise invalid(
                    "notch_position",
                    f"a notch inside the specimen (0 < x +- notch_width/2 < {self.length} m)",
                    x,
                )
        return self

    def to_specimen(self) -> Specimen:
        """Return the plain :class:`~beamparticle.geometry.specimen.Specimen` the models take."""
        return Specimen(**self.model_dump())

    @property
    def notch_centre(self) -> float:
        """x coordinate of the notch centre (m)."""
        return self.to_specimen().notch_centre

    @property
    def has_notch(self) -> bool:
        return self.to_specimen().has_notch


class MaterialConfig(Section):
    """Macroscopic elastic constants (Pa, dimensionless) and density (kg/m^3) of the concrete.

    The density gives a bending specimen its weight on the supports (2400 kg/m^3, a
    normal-weight concrete; 0 for a weightless beam).
    """

    young_modulus: float = Field(34e9, gt=0, description="Young's modulus (Pa)")
    poisson_ratio: float = Field(0.2, gt=-1, lt=0.5, description="Poisson ratio")
    density: float = Field(2400.0, ge=0, le=10000, description="density (kg/m^3)")


class LatticeConfig(Section):
    """Beam-particle mesh and beam properties.

    ``cell_size`` is the mean cell size (m): the mean cell area is ``cell_size**2``.
    ``beam_modulus`` (Pa) and ``inertia_factor`` (alpha in ``I = alpha t h^3 / 12``)
    default to ``None``: they are then calibrated from ``[material]`` with the packaged
    calibration table, or with ``calibration_table`` (a CSV file written by
    ``beamparticle calibrate``, needed for another ``min_distance_factor``).
    """

    cell_size: float = Field(0.002, gt=0, description="mean cell size (m)")
    min_distance_factor: float = Field(
        0.7, gt=0, le=0.8, description="seed minimum distance / cell_size"
    )
    beam_modulus: float | None = Field(None, gt=0, description="beam modulus E_b (Pa)")
    inertia_factor: float | None = Field(None, gt=0, description="alpha in I = alpha t h^3/12")
    calibration_table: str | None = Field(
        None, description="CSV table from `beamparticle calibrate` (default: packaged table)"
    )

    @model_validator(mode="after")
    def _both_or_neither(self) -> LatticeConfig:
        given = (self.beam_modulus is not None, self.inertia_factor is not None)
        if any(given) and not all(given):
            missing = "inertia_factor" if self.inertia_factor is None else "beam_modulus"
            raise invalid(
                missing,
                "both beam_modulus and inertia_factor, or neither (calibrated from [material])",
                None,
            )
        return self


#: stiffness reductions of a saw-tooth beam when ``[failure] teeth`` is not given
DEFAULT_TEETH = 10


class FailureConfig(Section):
    """Beam failure criterion ``(<eps>+/eps_cr)^p + (|dtheta|/theta_cr)^q >= 1``, and
    what a beam at it does (:mod:`beamparticle.lattice.laws`): break at once
    (``law = "brittle"``, the default) or lose its stiffness in ``teeth`` steps
    dissipating ``fracture_energy`` per unit facet area (``"sawtooth"``)."""

    critical_strain: float = Field(1.2e-4, gt=0, lt=1, description="eps_cr, tensile strain")
    critical_rotation: float = Field(2e-3, gt=0, lt=1, description="theta_cr (rad)")
    strain_exponent: float = Field(2.0, ge=1, le=10, description="p (at least 1)")
    rotation_exponent: float = Field(1.0, ge=1, le=10, description="q (at least 1)")
    threshold_weibull_modulus: float | None = Field(
        None, gt=0, description="Weibull modulus of random threshold factors (off if None)"
    )
    law: Literal["brittle", "sawtooth"] = Field(
        "brittle", description="brittle: a beam breaks at once; sawtooth: it softens"
    )
    fracture_energy: float | None = Field(
        None, gt=0, le=1e5, description="G_F (N/m) of the sawtooth law"
    )
    teeth: int | None = Field(
        None,
        ge=2,
        le=1000,
        description=f"stiffness reductions per beam (sawtooth; {DEFAULT_TEETH} if not given)",
    )

    @model_validator(mode="after")
    def _sawtooth_needs_energy(self) -> FailureConfig:
        if self.law == "sawtooth" and self.fracture_energy is None:
            raise invalid("fracture_energy", 'a value (N/m) with law = "sawtooth"', None)
        if self.law == "brittle" and self.fracture_energy is not None:
            raise invalid("law", '"sawtooth" when fracture_energy is set', self.law)
        if self.law == "brittle" and self.teeth is not None:
            # a brittle beam has no teeth: the key would be ignored
            raise invalid("law", '"sawtooth" when teeth is set', self.law)
        return self

    def to_law(self):
        """Return the :class:`~beamparticle.lattice.laws.FailureLaw` of the section."""
        from beamparticle.lattice.laws import BrittleLaw, SawtoothLaw

        if self.law == "sawtooth":
            teeth = DEFAULT_TEETH if self.teeth is None else self.teeth
            return SawtoothLaw(self.fracture_energy, teeth)
        return BrittleLaw()


def check_failure_law(
    failure: FailureConfig, *, study: str, usable: tuple[str, ...], why: str = ""
) -> None:
    """Raise naming ``failure.law`` if the study `study` cannot use the law of `failure`
    (it can use the laws `usable`; `why` says why not the others)."""
    if failure.law not in usable:
        laws = " or ".join(repr(law) for law in usable)
        reason = f": {why}" if why else ""
        raise invalid(
            "failure.law", f"{laws} (the study {study} uses no other{reason})", failure.law
        )


class ContactConfig(Section):
    """Contact of broken facets (Coulomb friction, penalty stiffness factors) and the
    friction of the fixed support of a bending test (the beam is held horizontally by a
    pin at the core cell above it)."""

    friction_coefficient: float = Field(0.3, ge=0, le=5, description="Coulomb mu (typical 0.3)")
    support_friction: float = Field(
        0.0, ge=0, le=5, description="Coulomb mu of the fixed (left) support plate"
    )
    normal_stiffness_factor: float = Field(1.0, gt=0, description="k_n / (E_b A / 2 l)")
    tangential_stiffness_factor: float = Field(1.0, gt=0, description="k_t / (6 E_b I / l^3)")


class SolverConfig(Section):
    """Linear solver: ``auto`` (CHOLMOD if installed), ``cholmod`` or ``superlu``."""

    backend: Literal["auto", "cholmod", "superlu"] = "auto"

    @model_validator(mode="after")
    def _backend_installed(self) -> SolverConfig:
        # A missing CHOLMOD is reported with the file, before any computation.
        from beamparticle.lattice.backends import get_backend

        try:
            get_backend(self.backend)
        except InputError as error:
            raise FieldError(error.detail, key="backend") from None
        return self


class BendingConfig(Section):
    """Three-point bending set-up: supports at +-span/2 about mid-length, load at mid-span.

    Load and supports act through rigid plates of width ``plate_width`` (m) so that the
    specimen is not crushed under a point load; the lattice's plates are ``hinged``
    (they turn about their centres) or held ``square``.
    """

    span: float = Field(0.80, gt=0, description="distance between the supports (m)")
    plate_width: float = Field(0.01, gt=0, description="width of loading and support plates (m)")
    plates: Literal["hinged", "square"] = Field(
        "hinged", description="lattice plates: turning about a hinge, or held square"
    )

    def to_layout(self) -> BendingLayout:
        """Return the plain :class:`~beamparticle.geometry.specimen.BendingLayout`."""
        return BendingLayout(span=self.span, plate_width=self.plate_width)


def check_bending_fits(specimen: SpecimenConfig, bending: BendingConfig) -> None:
    """Raise naming ``bending.plate_width`` if it is half the span or more, else
    ``bending.span`` or ``bending.plate_width`` (the one the file gave, the span if both or
    neither) if they do not fit on the specimen."""
    if bending.plate_width >= bending.span / 2:
        raise invalid("bending.plate_width", "less than half the span", bending.plate_width)
    if bending.span + bending.plate_width > specimen.length:
        given = bending.model_fields_set
        key = "plate_width" if given == {"plate_width"} else "span"
        raise invalid(
            f"bending.{key}",
            f"span + plate_width at most the specimen length ({specimen.length} m)",
            getattr(bending, key),
        )


class ShrinkageConfig(Section):
    """Source and parameters of the shrinkage eigenstrain applied before the test.

    Shared by the lattice and the continuum studies, so that both models are compared
    under the same field: ``none``; ``uniform`` (``strain``); ``profile`` (a drying-like
    erfc profile of ``surface_strain`` and ``penetration_depth`` from the
    ``drying_faces``); ``drying`` (the FE drying of the study's ``[drying]`` section at
    ``time``, default its end). See :mod:`beamparticle.coupling.shrinkage`.
    """

    source: Literal["none", "uniform", "profile", "drying"] = Field(
        "none", description="where the shrinkage field comes from"
    )
    strain: float | None = Field(
        None, gt=-0.05, lt=0.05, description="uniform eigenstrain (-), source 'uniform'"
    )
    surface_strain: float | None = Field(
        None, gt=-0.05, lt=0.05, description="eigenstrain on the drying faces (-), 'profile'"
    )
    penetration_depth: float | None = Field(
        None, gt=0, description="L = sqrt(D t) of the drying profile (m), 'profile'"
    )
    drying_faces: tuple[DryingFace, ...] = Field(
        ("top", "bottom"),
        min_length=1,
        strict=False,  # a TOML array is a list
        description="faces that dry, source 'profile'",
    )
    time: float | None = Field(
        None, gt=0, description="time of the drying field (s), source 'drying'; default end"
    )
    increments: int = Field(
        20, ge=1, le=10000, description="load steps of the shrinkage stage (continuum model)"
    )
    notch: Literal["after", "before"] = Field(
        "after", description="notch cut after the shrinkage (as in the reference study)"
    )
    creep_coefficient: float = Field(
        0.0,
        ge=0,
        le=10,
        description="creep coefficient phi: the shrinkage stresses relax by 1/(1 + phi) "
        "(effective modulus method); 0: no creep, as in the reference study",
    )

    @model_validator(mode="after")
    def _keys_of_the_source(self) -> ShrinkageConfig:
        needed = {
            "none": (),
            "uniform": ("strain",),
            "profile": ("surface_strain", "penetration_depth"),
            "drying": (),
        }[self.source]
        for key in needed:
            if getattr(self, key) is None:
                raise invalid(key, f"a value with source = {self.source!r}", None)
        optional = ("time",) if self.source == "drying" else ()
        for key in ("strain", "surface_strain", "penetration_depth", "time"):
            if key not in needed + optional and getattr(self, key) is not None:
                raise invalid(key, f"no {key} with source = {self.source!r}", getattr(self, key))
        return self


def check_shrinkage_sections(shrinkage: ShrinkageConfig, drying) -> None:
    """Raise naming the key if ``[shrinkage]`` and ``[drying]`` do not go together."""
    if drying is not None and shrinkage.source != "drying":
        raise invalid(
            "drying",
            "no [drying] section unless shrinkage.source = 'drying'",
            "a [drying] section",
        )
    if shrinkage.source == "drying" and shrinkage.time is not None:
        from beamparticle.drying import DryingConfig

        duration = (drying or DryingConfig()).duration
        if shrinkage.time > duration:
            raise invalid(
                "shrinkage.time",
                f"a time within the drying duration ({duration:g} s)",
                shrinkage.time,
            )


class StudyConfig(Section):
    """Base of the top-level model of a study file.

    :attr:`unused_keys` names the keys of shared sections that a study takes with the
    section but does not use (``material.density`` where nothing is weighed), each with
    the reason: a value other than the key's default is refused, so that a key is never
    ignored.
    """

    study: str
    seed: int = Field(0, ge=0, description="seed of the random number generator")

    #: dotted key -> why the study does not use it
    unused_keys: ClassVar[dict[str, str]] = {}

    @model_validator(mode="after")
    def _sections_agree(self) -> StudyConfig:
        _specimen_and_cell(self)
        _refuse_unused(self)
        return self


def _refuse_unused(config: StudyConfig) -> None:
    """Raise naming the first key of ``unused_keys`` set to another value than its default."""
    for dotted, reason in type(config).unused_keys.items():
        section_name, key = dotted.split(".")
        section = getattr(config, section_name, None)
        if section is None:
            continue
        value, default = getattr(section, key), type(section).model_fields[key].default
        if value != default:
            raise invalid(
                dotted,
                f"no {key} in a {config.study} study ({reason}); leave it out",
                value,
            )


def _specimen_and_cell(config: BaseModel) -> None:
    """Check that the cells are smaller than the specimen (if both sections exist), and
    that the packaged calibration reaches the material's Poisson ratio."""
    specimen = getattr(config, "specimen", None)
    lattice = getattr(config, "lattice", None)
    material = getattr(config, "material", None)
    packaged = (
        lattice is not None
        and material is not None
        and lattice.beam_modulus is None
        and lattice.calibration_table is None
        and lattice.min_distance_factor == 0.7
    )
    if packaged:
        from beamparticle.lattice.calibration import calibrate

        try:
            calibrate(material.young_modulus, material.poisson_ratio)
        except InputError as error:
            raise FieldError(error.detail, key=error.key) from None
    if specimen is None or lattice is None:
        return
    smallest = min(specimen.length, specimen.height)
    if lattice.cell_size > smallest / 2:
        raise invalid(
            "lattice.cell_size",
            f"at most half the smallest specimen side ({smallest / 2:g} m)",
            lattice.cell_size,
        )
