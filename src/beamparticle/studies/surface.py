"""Study ``surface_cracking``: the plan view of a drying face and its crack network.

The glue from the study file to the models (the physics is documented in
:mod:`beamparticle.lattice.skin` and :mod:`beamparticle.coupling.skin`):

1. the FE drying of a section through the depth (``[drying]``; the section is
   ``SECTION_WIDTH`` wide and ``surface.substrate_depth`` deep, drying through its top
   face, its other faces sealed: a one-dimensional drying), and with
   ``surface.drying_edges`` that of a section across the patch per direction, drying
   through its face and those edges too (``drying_across_x/``, ``drying_across_y/``);
2. the skin's shrinkage relative to the substrate beneath it at every time step of
   the drying (``skin_shrinkage.csv``, ``skin_shrinkage.png``; with drying edges a
   field in the plane, :class:`~beamparticle.coupling.skin.InPlaneSkinShrinkage`,
   ``skin_shrinkage_across_*.csv``, ``skin_shrinkage_profiles.png``);
3. the plan-view lattice of the patch (``surface.width x surface.height``, thickness
   the skin depth), bonded to its substrate by the shear-lag foundation
   ``k = G_s / h`` or free, with held edges; the shrinkage followed in stages from
   the start of drying to the end, cut at the output times (and where the history
   turns back; with drying edges, stages of changing patterns,
   :func:`~beamparticle.lattice.skin.pattern_loading`);
4. at each output time: the crack pattern (``patterns/t_<days>d.png``, ``.vtu``), the
   crack length per unit area and mean opening, and the pattern rendered at
   ``output.pixel_size`` (each crack drawn at its opening, at least
   ``output.min_crack_width``, default one pixel: a lattice opening of a few µm is
   far below a 50 µm pixel) and measured by the image pipeline of ``analyze-image``
   (:func:`beamparticle.imaging.pipeline.analyze_cracks`, default options):
   ``statistics_vs_time.csv`` and ``.png``;
5. at the end: ``regions.csv`` and ``distribution.csv`` at the top of the run
   directory, the full analysis (figures, its own ``summary.json``) in
   ``image_analysis/``, the rendered image ``rendered_cracks.png``,
   ``crack_openings.csv``, ``crack_pattern.png``, ``events.csv``, ``breaks.csv``
   (the time of each break, a beam removed) and the summary keys of ``analyze-image``
   (Weibull shape and scale with their intervals, KS test) beside the study's; the final
   statistics also as ``drying_cracks_surface_*`` keys, which a campaign
   (``beamparticle campaign``, one case per restraint) averages over its realizations.

The skin's beams follow ``[failure] law`` (:mod:`beamparticle.lattice.laws`): brittle
by default; with ``"sawtooth"`` they soften tooth by tooth before they are removed (the
crack patterns are those of the removed beams), and the summary gives the teeth
(``n_soften_events``) and the energy dissipated by mechanism
(``dissipated_energy_softening_J`` and the others).

Under a uniform shrinkage a bonded skin deforms affinely far from its edges: which
beam breaks first would be decided by round-off. The heterogeneity that makes the
pattern is a scatter of the beam thresholds, a Weibull factor of modulus
``failure.threshold_weibull_modulus`` (default 8 in this study, an assumed scatter
of a concrete skin, not identified on tests).
"""

from __future__ import annotations

import shutil
import time
from typing import Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from beamparticle.config import (
    ContactConfig,
    FailureConfig,
    LatticeConfig,
    MaterialConfig,
    Section,
    SolverConfig,
    StudyConfig,
)
from beamparticle.coupling.shrinkage import beam_eigenstrain
from beamparticle.coupling.skin import (
    InPlaneSkinShrinkage,
    skin_shrinkage_history,
    skin_shrinkage_profiles,
)
from beamparticle.drying import DryingConfig, simulate_drying
from beamparticle.drying.figures import save_figures as save_drying_figures
from beamparticle.errors import invalid
from beamparticle.geometry.specimen import Specimen
from beamparticle.imaging.pipeline import PIXEL_SIZE_RANGE, AnalysisOptions, analyze_cracks
from beamparticle.imaging.render import render_cracks
from beamparticle.io import write_csv
from beamparticle.io.surface_figures import (
    plot_crack_segments,
    plot_skin_profiles,
    plot_skin_shrinkage,
    plot_statistics_vs_time,
)
from beamparticle.lattice.fracture import FractureOptions
from beamparticle.lattice.skin import (
    SkinRestraint,
    far_field_onset,
    pattern_loading,
    shear_lag_length,
    shear_lag_stiffness,
    shrink_skin,
    skin_loading,
)
from beamparticle.lattice.stages import write_snapshot
from beamparticle.lattice.surface_cracks import surface_cracks
from beamparticle.sections import with_updates
from beamparticle.studies.common import (
    QUICK_CELLS,
    contact_law_from_config,
    criterion_from_config,
    failure_law_from_config,
    lattice_for_study,
)
from beamparticle.studies.drying import QUICK_COARSENING
from beamparticle.study import ProblemSize, Study

__all__ = ["SurfaceConfig", "SurfaceOutputConfig", "SurfaceStudyConfig", "STUDY", "quick"]

DAY = 86400.0
#: width (m) of the drying section through the depth (sealed sides: a 1D drying)
SECTION_WIDTH = 0.01
#: quick runs: the patch at most this wide and high (m)
QUICK_PATCH = 0.06
#: the default threshold scatter of this study (see the module docstring)
SKIN_WEIBULL_MODULUS = 8.0

Edge = Literal["left", "right", "bottom", "top"]


class SurfaceConfig(Section):
    """The patch of skin, its depth, what holds it (lengths in m, moduli in Pa)."""

    width: float = Field(0.15, gt=0, description="patch side along x (m)")
    height: float = Field(0.15, gt=0, description="patch side along y (m)")
    skin_depth: float = Field(0.005, gt=0, description="depth h of the skin (m)")
    substrate_depth: float = Field(
        0.10, gt=0, description="depth of the drying section under the face (m)"
    )
    restraint: Literal["bonded", "free"] = Field(
        "bonded", description="bonded: shear-lag foundation k = G_s / h; free: none"
    )
    held_edges: tuple[Edge, ...] = Field(
        (), strict=False, description="edges whose cells are held (a wall on its slab)"
    )
    drying_edges: tuple[Edge, ...] = Field(
        (), strict=False, description="edges that dry as well as the face (the specimen's sides)"
    )
    substrate_young_modulus: float | None = Field(
        None, gt=0, description="E_s of the substrate (Pa); default [material] young_modulus"
    )
    substrate_poisson_ratio: float | None = Field(
        None, gt=-1, lt=0.5, description="nu_s of the substrate; default [material]"
    )

    @model_validator(mode="after")
    def _consistent(self) -> SurfaceConfig:
        if self.skin_depth >= self.substrate_depth:
            raise invalid(
                "skin_depth",
                f"less than substrate_depth = {self.substrate_depth} m",
                self.skin_depth,
            )
        for key in ("held_edges", "drying_edges"):
            edges = getattr(self, key)
            if len(set(edges)) != len(edges):
                raise invalid(key, "each edge at most once", list(edges))
        return self


class SurfaceFailureConfig(FailureConfig):
    """The failure criterion, with a threshold scatter by default (see the study)."""

    threshold_weibull_modulus: float | None = Field(
        SKIN_WEIBULL_MODULUS, gt=0, description="Weibull modulus of the threshold factors"
    )


class SurfaceOutputConfig(Section):
    """Output times (s), the rendering of the pattern and its image analysis."""

    times: list[float] | None = Field(
        None, description="output times (s); default the [drying] output times"
    )
    pixel_size: float = Field(
        50e-6,
        ge=PIXEL_SIZE_RANGE[0],
        le=PIXEL_SIZE_RANGE[1],
        description="pixel of the rendered image (m): the reference study's camera",
    )
    min_crack_width: float | None = Field(
        None, gt=0, description="narrowest crack drawn (m); default one pixel"
    )
    analyze: Literal["all", "final"] = Field(
        "all", description="image analysis at every output time, or at the end only"
    )
    ks_samples: int = Field(
        199, ge=0, le=100_000, description="Monte Carlo samples of the KS p-value"
    )


def _lattice_default() -> LatticeConfig:
    return LatticeConfig(cell_size=0.001)


def _drying_default() -> DryingConfig:
    return DryingConfig(drying_faces=["top"])


class SurfaceStudyConfig(StudyConfig):
    """Top-level model of a ``study = "surface_cracking"`` file."""

    surface: SurfaceConfig = Field(default_factory=SurfaceConfig)
    material: MaterialConfig = Field(default_factory=MaterialConfig)
    lattice: LatticeConfig = Field(default_factory=_lattice_default)
    failure: SurfaceFailureConfig = Field(default_factory=SurfaceFailureConfig)
    contact: ContactConfig = Field(default_factory=ContactConfig)
    drying: DryingConfig = Field(default_factory=_drying_default)
    solver: SolverConfig = Field(default_factory=SolverConfig)
    output: SurfaceOutputConfig = Field(default_factory=SurfaceOutputConfig)

    @field_validator("drying", mode="before")
    @classmethod
    def _face_dries(cls, value):
        """The section through the depth dries through its top face (the skin's face)."""
        if isinstance(value, dict) and "drying_faces" not in value:
            return {**value, "drying_faces": ["top"]}
        return value

    @model_validator(mode="after")
    def _sections_fit(self) -> SurfaceStudyConfig:
        smallest = min(self.surface.width, self.surface.height)
        if self.lattice.cell_size > smallest / 4:
            raise invalid(
                "lattice.cell_size",
                f"at most a quarter of the smallest patch side ({smallest / 4:g} m)",
                self.lattice.cell_size,
            )
        if list(self.drying.drying_faces) != ["top"]:
            raise invalid(
                "drying.drying_faces",
                "['top'] (the section through the depth dries through the face; "
                "drying edges are surface.drying_edges)",
                list(self.drying.drying_faces),
            )
        if self.output.times is not None:
            times = self.output.times
            if not times:
                raise invalid("output.times", "at least one time", times)
            for when in times:
                if not 0 < when <= self.drying.duration:
                    raise invalid(
                        "output.times",
                        f"times in (0, drying.duration = {self.drying.duration:g} s]",
                        when,
                    )
            if any(b <= a for a, b in zip(times, times[1:], strict=False)):
                raise invalid("output.times", "strictly increasing times", times)
        return self

    @property
    def output_times(self) -> tuple[float, ...]:
        if self.output.times is not None:
            return tuple(self.output.times)
        return self.drying.resolved_output_times


def quick(config: SurfaceStudyConfig) -> SurfaceStudyConfig:
    """Cells twice as large, the patch at most QUICK_PATCH a side, a coarser drying."""
    drying = config.drying.coarsened(QUICK_COARSENING).model_dump()
    drying["drying_faces"] = ["top"]
    return with_updates(
        config,
        {
            "lattice.cell_size": config.lattice.cell_size * QUICK_CELLS,
            "surface.width": min(config.surface.width, QUICK_PATCH),
            "surface.height": min(config.surface.height, QUICK_PATCH),
            "drying": drying,
        },
    )


def size(config: SurfaceStudyConfig) -> ProblemSize:
    cells = config.surface.width * config.surface.height / config.lattice.cell_size**2
    return ProblemSize(cells=cells, cell_key="lattice.cell_size")


def skin_restraint(config: SurfaceStudyConfig) -> tuple[SkinRestraint, float]:
    """The restraint of the skin of `config` and the shear-lag stiffness ``k = G_s / h``
    (N/m^3) of its substrate (the restraint's stiffness is 0 for a free skin)."""
    surface, material = config.surface, config.material
    modulus = surface.substrate_young_modulus or material.young_modulus
    poisson = (
        material.poisson_ratio
        if surface.substrate_poisson_ratio is None
        else surface.substrate_poisson_ratio
    )
    k = shear_lag_stiffness(modulus, poisson, surface.skin_depth)
    stiffness = k if surface.restraint == "bonded" else 0.0
    return SkinRestraint(stiffness, tuple(surface.held_edges)), k


#: the sections across the patch: (name, patch edges at the section's left and right)
ACROSS = (("across_x", ("left", "right")), ("across_y", ("bottom", "top")))
#: the point of a section farthest from its drying sides, as a fraction of its length
FARTHEST = {("left",): 1.0, ("right",): 0.0, ("left", "right"): 0.5}


def _edge_profiles(config: SurfaceStudyConfig, times, run_dir, drying_solver, progress):
    """The skin shrinkage across the patch where its edges dry: per direction
    (``across_x``, ``across_y``) the :class:`~beamparticle.coupling.skin.SkinProfiles`
    of a section through the depth as long as the patch, drying through the face and
    the drying edges at its ends (None where neither edge of the direction dries).
    Each drying is written to ``drying_<name>/``."""
    surface = config.surface
    lengths = {"across_x": surface.width, "across_y": surface.height}
    profiles = {}
    for name, (low, high) in ACROSS:
        sides = [
            side for side, edge in (("left", low), ("right", high)) if edge in surface.drying_edges
        ]
        if not sides:
            profiles[name] = None
            continue
        section = Specimen(lengths[name], surface.substrate_depth, 1.0)
        drying_config = config.drying.model_copy(update={"drying_faces": ["top", *sides]})
        drying = (drying_solver or simulate_drying)(section, drying_config, progress=progress)
        directory = run_dir.path(f"drying_{name}/mass_loss.csv").parent
        drying.save(directory)
        save_drying_figures(drying, directory)
        profiles[name] = skin_shrinkage_profiles(
            drying,
            times,
            skin_depth=surface.skin_depth,
            face_y=surface.substrate_depth,
            positions=drying.mesh.x,
            far_position=FARTHEST[tuple(sides)] * lengths[name],
        )
    return profiles


def _label(seconds: float) -> str:
    return f"t_{seconds / DAY:07.2f}d".replace(".", "_")


def _analyze(cracks, extent, config: SurfaceStudyConfig, rng):
    """Render `cracks` and run the image pipeline on the picture; return both."""
    image = render_cracks(
        cracks.segments,
        cracks.openings,
        pixel_size=config.output.pixel_size,
        extent=extent,
        min_width=config.output.min_crack_width,
    )
    options = AnalysisOptions(
        pixel_size=config.output.pixel_size, ks_samples=config.output.ks_samples
    )
    return image, analyze_cracks(image, options, rng=rng)


#: summary keys a campaign averages over its realizations (the ``drying_cracks_`` ones),
#: from the keys of this study's summary
CAMPAIGN_KEYS = {
    "drying_cracks_surface_n_broken_beams": "n_broken_beams",
    "drying_cracks_surface_length_per_area_m_per_m2": "crack_length_per_area_m_per_m2",
    "drying_cracks_surface_mean_opening_m": "mean_opening_m",
    "drying_cracks_surface_n_regions": "n_regions",
    "drying_cracks_surface_mean_equivalent_radius_m": "mean_equivalent_radius_m",
    "drying_cracks_surface_weibull_shape": "weibull_shape",
    "drying_cracks_surface_weibull_scale_m": "weibull_scale_m",
}


def _campaign_statistics(summary: dict) -> dict:
    """The final crack statistics under the keys a campaign averages (NaN for none)."""
    return {
        key: float("nan") if summary.get(name) is None else float(summary[name])
        for key, name in CAMPAIGN_KEYS.items()
    }


class _Clock:
    """Wall time (s) of the parts of a run, summed by name."""

    def __init__(self):
        self.laps: dict[str, float] = {}
        self._last = time.perf_counter()

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.laps[name] = self.laps.get(name, 0.0) + now - self._last
        self._last = now


def _write_grey(path, image: np.ndarray) -> None:
    """Write the grey `image` (values in [0, 1]) as a 16-bit grey PNG (lossless enough
    for the analysis to find the same regions in the file)."""
    from skimage import io

    io.imsave(path, np.round(np.clip(image, 0, 1) * 65535).astype(np.uint16), check_contrast=False)


def run(config: SurfaceStudyConfig, run_dir, *, progress, drying_solver=None) -> dict:
    """Dry the section, shrink the skin, write patterns, statistics and the image analysis."""
    rng = np.random.default_rng(config.seed)
    surface = config.surface
    clock = _Clock()
    # 1-2. the drying through the depth and the skin's relative shrinkage
    section = Specimen(SECTION_WIDTH, surface.substrate_depth, 1.0)
    drying_config = config.drying.model_copy(update={"drying_faces": ["top"]})
    drying = (drying_solver or simulate_drying)(section, drying_config, progress=progress)
    drying_dir = run_dir.path("drying/mass_loss.csv").parent
    drying.save(drying_dir)
    save_drying_figures(drying, drying_dir)
    history = skin_shrinkage_history(
        drying,
        drying.step_times,
        skin_depth=surface.skin_depth,
        face_y=surface.substrate_depth,
        x=SECTION_WIDTH / 2,
    )
    write_csv(run_dir.path("skin_shrinkage.csv"), history.columns())
    plot_skin_shrinkage(history.columns(), run_dir.path("skin_shrinkage.png"))
    output_times = config.output_times
    edges = _edge_profiles(config, history.times, run_dir, drying_solver, progress)
    clock.lap("drying")
    # 3. the skin
    patch = Specimen(surface.width, surface.height, surface.skin_depth)
    lattice, properties = lattice_for_study(
        patch, config.lattice, config.material, rng=rng, progress=progress
    )
    criterion = criterion_from_config(config.failure, lattice.n_beams, rng=rng)
    failure_law = failure_law_from_config(config.failure, study=config.study)
    restraint, k = skin_restraint(config)
    if surface.drying_edges:  # a shrinkage that varies in the plane: stages of patterns
        field = InPlaneSkinShrinkage(history, edges["across_x"], edges["across_y"])
        for name, profiles in edges.items():
            if profiles is not None:
                write_csv(
                    run_dir.path(f"skin_shrinkage_{name}.csv"), profiles.columns(output_times)
                )
        plot_skin_profiles(
            field,
            [name for name, p in edges.items() if p is not None],
            output_times,
            run_dir.path("skin_shrinkage_profiles.png"),
        )
        loading = pattern_loading(
            history.times,
            lambda t: beam_eigenstrain(lattice, field.at(lattice.positions, t)),
            output_times,
        )
    else:
        loading = skin_loading(history.times, history.relative, output_times)
    clock.lap("lattice")
    result = shrink_skin(
        lattice,
        criterion,
        contact_law_from_config(config.contact),
        restraint,
        loading,
        failure_law=failure_law,
        options=FractureOptions(backend=config.solver.backend),
        progress=progress,
    )
    clock.lap("fracture")
    result.save(run_dir.staging)
    breaks = result.kind == "break"
    break_times = np.array(
        [
            loading.time_of(s, lam)
            for s, lam in zip(result.stage[breaks], result.load[breaks], strict=True)
        ]
    )
    write_csv(
        run_dir.path("breaks.csv"),
        {
            "beam": result.beam[breaks],
            "stage": result.stage[breaks],
            "time_s": break_times,
            "stable": result.stable[breaks],
        },
    )
    # 4. the output times
    extent = tuple(float(v) for v in lattice.specimen.bounds)
    area = surface.width * surface.height
    rows, final = [], None
    analysis_rng = np.random.default_rng(config.seed)
    for index, at in enumerate(output_times):
        stage = loading.output_stages[float(at)]
        end = result.stage_ends.get(stage)
        if end is None:  # the run stopped before
            break
        cracks = surface_cracks(lattice, end.intact, end.facet_gap)
        label = _label(at)
        plot_crack_segments(
            cracks.segments,
            extent,
            run_dir.path(f"patterns/{label}.png"),
            title=f"cracks after {at / DAY:g} days ({cracks.count} broken facets)",
        )
        write_snapshot(
            run_dir.path(f"patterns/{label}.vtu"),
            lattice,
            end.u,
            end.intact,
            loading.eigenstrain_after(stage, lattice.n_beams),
        )
        row = {
            "time_s": float(at),
            "relative_strain": history.at(at),
            "n_broken_beams": cracks.count,
            "crack_length_per_area_m_per_m2": cracks.length_density(area),
            "mean_opening_m": cracks.mean_opening(),
        }
        last = index == len(output_times) - 1
        if config.output.analyze == "all" or last:
            clock.lap("output_times")
            image, analysis = _analyze(cracks, extent, config, analysis_rng)
            clock.lap("image_analysis")
            stats = analysis.results()
            row.update(
                {
                    "n_regions": stats["n_regions"],
                    "mean_equivalent_radius_m": stats["mean_equivalent_radius_m"],
                    "weibull_shape": stats["weibull_shape"],
                    "weibull_scale_m": stats["weibull_scale_m"],
                }
            )
            final = (at, cracks, image, analysis)
        rows.append(row)
    columns = {
        key: np.array([np.nan if row.get(key) is None else row[key] for row in rows], dtype=float)
        for key in (
            "time_s",
            "relative_strain",
            "n_broken_beams",
            "crack_length_per_area_m_per_m2",
            "mean_opening_m",
            "n_regions",
            "mean_equivalent_radius_m",
            "weibull_shape",
            "weibull_scale_m",
        )
    }
    write_csv(run_dir.path("statistics_vs_time.csv"), columns)
    if rows:
        plot_statistics_vs_time(columns, run_dir.path("statistics_vs_time.png"))
    summary = {
        "n_cells": lattice.n_cells,
        "n_beams": lattice.n_beams,
        "beam_modulus": properties.beam_modulus,
        "inertia_factor": properties.inertia_factor,
        "foundation_stiffness_N_per_m3": restraint.stiffness,
        "shear_lag_length_m": shear_lag_length(properties.beam_modulus, surface.skin_depth, k)
        if restraint.bonded
        else None,
        "far_field_onset_strain": -far_field_onset(criterion),
        "final_relative_strain": history.at(output_times[-1]),
        "largest_relative_strain": loading.largest_strain,
        "drying_edges": list(surface.drying_edges),
        "n_stages": len(loading.names),
        "n_broken_beams": int(np.count_nonzero(~result.intact)),
        "n_events": int(result.kind.size),
        "energy_balance_error": result.energy_balance_error,
        # with softening beams: the teeth and the energy dissipated by mechanism
        **failure_law.summary(result, np.ones(result.kind.size, dtype=bool)),
        "stop_reason": str(result.stop_reason),
        "stop_detail": result.stop_detail,
        "released_fragments": result.released_fragments,
        "n_solves": result.n_solves,
        "n_factorizations": result.n_factorizations,
        "first_break_time_s": float(break_times[0]) if break_times.size else None,
    }
    # 5. the end
    if final is not None:
        at, cracks, image, analysis = final
        write_csv(run_dir.path("crack_openings.csv"), cracks.columns())
        plot_crack_segments(
            cracks.segments,
            extent,
            run_dir.path("crack_pattern.png"),
            title=f"surface cracks after {at / DAY:g} days",
        )
        _write_grey(run_dir.path("rendered_cracks.png"), image)
        analysis.save(
            run_dir.path("image_analysis/summary.json").parent,
            metadata={"command": "surface_cracking", "time_s": float(at)},
        )
        for name in ("regions.csv", "distribution.csv"):  # the tables at the top as well
            shutil.copyfile(run_dir.path(f"image_analysis/{name}"), run_dir.path(name))
        summary.update(
            {
                "crack_length_per_area_m_per_m2": cracks.length_density(area),
                "mean_opening_m": cracks.mean_opening(),
                "analysis_time_s": float(at),
            }
        )
        summary.update(analysis.results())
    summary.update(_campaign_statistics(summary))
    clock.lap("output_times")
    summary["timings_s"] = clock.laps
    return summary


STUDY = Study(
    "surface_cracking",
    SurfaceStudyConfig,
    run,
    "plan view of a drying skin on its substrate: crack network and its image statistics",
    quick=quick,
    size=size,
    reads_dryings=True,
)
