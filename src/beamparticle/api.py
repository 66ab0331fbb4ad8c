"""The Python API: what the command line does, from a notebook or a script.

Four functions, each the command of the same name (the command line calls them, so
that the two cannot drift), each returning a :class:`Run` (the run directory, its
summary and tables):

- :func:`load`: a study file (or a dict) validated as ``beamparticle run`` validates
  it, with overrides by dotted key;
- :func:`run`: a study, into its run directory;
- :func:`campaign`: a Monte Carlo campaign (cases x random meshes, calibration) on dask;
- :func:`analyze_image`: a photograph (or an array) of a cracked surface.

Bad input raises :class:`~beamparticle.errors.InputError` naming the key or the file,
with the message the command line prints. Progress is shown on standard error (rich:
bars in a terminal and in Jupyter, a line a task in a log) unless ``progress=False``.

Tables are read as dicts of numpy arrays, one per column (``run.table("force_
displacement")["force_N"]``): the arrays the package computes with, without a
dependency on pandas; ``pandas.DataFrame(run.table(name))`` makes a DataFrame of one.

>>> import beamparticle as bp                                   # doctest: +SKIP
>>> config = bp.load("examples/three_point_bending.toml", {"seed": 3})  # doctest: +SKIP
>>> result = bp.run(config, quick=True)                         # doctest: +SKIP
>>> result.summary["results"]["peak_force_N"]                   # doctest: +SKIP
"""

from __future__ import annotations

import time
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from beamparticle.errors import InputError

__all__ = ["Run", "analyze_image", "campaign", "load", "run"]


@dataclass(frozen=True)
class Run:
    """A run directory written by :func:`run`, :func:`campaign` or :func:`analyze_image`.

    Attributes
    ----------
    path : Path
        the run directory.
    summary : dict
        the content of its ``summary.json`` (for a campaign, ``campaign.json``).
    outcome : object, optional
        what the run returned beyond its files: the
        :class:`~beamparticle.imaging.pipeline.CrackAnalysis` of an image (its arrays:
        masks, skeleton, regions), the
        :class:`~beamparticle.campaigns.runner.CampaignOutcome` of a campaign.
    """

    path: Path
    summary: dict[str, Any]
    outcome: Any = field(default=None, repr=False, compare=False)

    @property
    def results(self) -> dict[str, Any]:
        """The key numbers (``summary["results"]``; empty for a campaign)."""
        return self.summary.get("results", {})

    @property
    def tables(self) -> tuple[str, ...]:
        """The names of the CSV tables of the run (paths under it, without ``.csv``)."""
        return tuple(
            sorted(str(p.relative_to(self.path).with_suffix("")) for p in self.path.rglob("*.csv"))
        )

    @property
    def figures(self) -> tuple[Path, ...]:
        """The PNG figures of the run."""
        return tuple(sorted(self.path.rglob("*.png")))

    def table(self, name: str) -> dict[str, np.ndarray]:
        """Return the table `name` (a name of :attr:`tables`) as ``{column: array}``."""
        from beamparticle.io import read_csv

        path = self.path / f"{name}.csv"
        if not path.is_file():
            known = ", ".join(self.tables) or "none"
            raise InputError(
                f"expected one of the run's tables ({known}), got {name!r}", key="table"
            )
        return read_csv(path)

    def plot(self, name: str | None = None):
        """Show the run's figures (the one whose file stem is `name`, or all).

        In a notebook they are displayed; elsewhere the paths are returned, to open.
        """
        chosen = [p for p in self.figures if name is None or p.stem == name]
        if name is not None and not chosen:
            known = ", ".join(p.stem for p in self.figures) or "none"
            raise InputError(
                f"expected one of the run's figures ({known}), got {name!r}", key="figure"
            )
        try:
            from IPython import get_ipython
            from IPython.display import Image, display
        except ImportError:
            return chosen
        if get_ipython() is None:
            return chosen
        for path in chosen:
            display(Image(filename=str(path)))
        return None


def _progress(progress):
    """The progress reporter of `progress`: True for rich, False for none, or one given."""
    if progress is True:
        from beamparticle.terminal import RichProgress

        return RichProgress()
    if progress is False or progress is None:
        from beamparticle.progress import NullProgress

        return nullcontext(NullProgress())
    return nullcontext(progress)


def load(source: str | Path | dict, overrides: dict[str, Any] | None = None, /, **keys: Any):
    """Return the validated config of the study file (or dict) `source`.

    Parameters
    ----------
    source : str, Path or dict
        a study file (TOML, SI units), or its content as a dict.
    overrides : dict, optional
        values by dotted key, as a campaign's cases give them
        (``{"failure.critical_strain": 1.4e-4, "seed": 3}``).
    **keys
        more overrides, ``__`` for the dot (``failure__critical_strain=1.4e-4``).

    Raises
    ------
    InputError
        naming the file and the key, as ``beamparticle run`` reports it.

    Examples
    --------
    >>> config = load({"study": "lattice_elastic"}, {"lattice.cell_size": 0.004})
    >>> config.study, config.lattice.cell_size
    ('lattice_elastic', 0.004)
    >>> load({"study": "lattice_elastic", "lattice": {"cel_size": 1}})
    Traceback (most recent call last):
    beamparticle.errors.InputError: lattice.cel_size: unknown key
    """
    from beamparticle.campaigns.overrides import apply_overrides
    from beamparticle.study import load_study, parse_study

    dotted = {**(overrides or {}), **{k.replace("__", "."): v for k, v in keys.items()}}
    if isinstance(source, dict):
        config = parse_study(dict(source))
        where = "study"
    else:
        config = load_study(source)
        where = str(source)
    return apply_overrides(config, dotted, where=where)


def _default_out(stem: str) -> Path:
    return Path("runs") / f"{stem}-{time.strftime('%Y%m%d-%H%M%S')}"


def run(
    config,
    out: str | Path | None = None,
    *,
    quick: bool = False,
    seed: int | None = None,
    overwrite: bool = False,
    progress=True,
    max_cells: int = 2_000_000,
    max_elements: int = 2_000_000,
    inputs: tuple[str | Path, ...] = (),
) -> Run:
    """Run the study `config` (from :func:`load`, or a study file's path) into `out`.

    Parameters
    ----------
    config : study config, str or Path
        a validated config, or a study file (loaded by :func:`load`).
    out : str or Path, optional
        the run directory (default ``runs/<study>-<date-time>``); it must not exist or
        be empty unless `overwrite` (which replaces only the files of an earlier run).
    quick : bool
        the study's small, fast version (coarser cells or elements, fewer steps).
    seed : int, optional
        replaces the study's seed.
    progress : bool or Progress
        rich progress on standard error (True), none (False), or a reporter.
    max_cells, max_elements : int
        the largest lattice and FE mesh allowed.
    inputs : tuple of paths
        files the run directory must not hold (the study file is one).
    """
    from beamparticle.study import SizeLimits, run_study

    if isinstance(config, (str, Path)):
        inputs = (*inputs, config)
        config = load(config)
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise InputError(f"expected a non-negative integer, got {seed!r}", key="seed")
        config = load(config.model_dump(mode="json"), {"seed": seed})
    for key, value in (("max_cells", max_cells), ("max_elements", max_elements)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise InputError(f"expected a positive integer, got {value!r}", key=key)
    target = Path(out) if out is not None else _default_out(config.study)
    with _progress(progress) as reporter:
        outcome = run_study(
            config,
            target,
            quick=quick,
            overwrite=overwrite,
            progress=reporter,
            limits=SizeLimits(max_cells=max_cells, max_elements=max_elements),
            inputs=inputs,
        )
    return Run(path=Path(outcome.directory), summary=outcome.summary)


def campaign(
    path: str | Path,
    out: str | Path | None = None,
    *,
    resume: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    quick: bool = False,
    progress=True,
    on_group=None,
) -> Run:
    """Run the campaign file `path` (cases x random meshes, calibration) into `out`.

    Parameters
    ----------
    path : str or Path
        the campaign file (TOML).
    out : str or Path, optional
        the output directory (default ``runs/<file>-<date-time>``).
    resume : bool
        continue the campaign already in `out` (what is complete is not recomputed).
    workers : int, optional
        local worker processes (default: the cores); not with `scheduler`.
    scheduler : str, optional
        an existing dask scheduler, ``tcp://HOST:PORT``.
    quick : bool
        the campaign's small, fast version.
    progress : bool or Progress
        as in :func:`run`.
    on_group : callable, optional
        called with each case of a model (or calibration evaluation) when it ends.

    The returned :class:`Run`'s ``outcome`` is the campaign's outcome (realizations
    computed, failures, calibrations); its tables are the campaign's (``cases``,
    ``mean_curves``...).
    """
    import json

    from beamparticle.campaigns.cluster import check_scheduler_address, check_workers
    from beamparticle.campaigns.resolve import load_campaign
    from beamparticle.campaigns.resume import CAMPAIGN_FILE
    from beamparticle.campaigns.runner import ClusterOptions, run_campaign

    path = Path(path)
    if workers is not None and scheduler is not None:
        raise InputError(
            "not with --scheduler (the scheduler's workers run the campaign)", key="--workers"
        )
    check_workers(workers)
    if scheduler is not None:
        check_scheduler_address(scheduler)
    target = Path(out) if out is not None else _default_out(path.stem)
    resolved = load_campaign(path, quick=quick)
    with _progress(progress) as reporter:
        outcome = run_campaign(
            resolved,
            target,
            resume=resume,
            cluster=ClusterOptions(workers=workers, scheduler=scheduler),
            progress=reporter,
            on_group=on_group,
        )
    directory = Path(outcome.directory)
    summary = json.loads((directory / CAMPAIGN_FILE).read_text())
    return Run(path=directory, summary=summary, outcome=outcome)


def analyze_image(
    image: str | Path | np.ndarray,
    out: str | Path | None = None,
    *,
    pixel_size: float | None = None,
    options=None,
    overwrite: bool = False,
    seed: int = 0,
    figures: bool = True,
    max_pixels: int | None = None,
    page: int | None = None,
    progress=True,
    inputs: tuple[str | Path, ...] = (),
    metadata: dict[str, Any] | None = None,
    **option_values: Any,
) -> Run:
    """Analyse the crack image `image` (a file, or a grey or colour array) into `out`.

    Parameters
    ----------
    image : str, Path or ndarray
        a PNG, JPEG or TIFF file, or an array (:func:`~beamparticle.imaging.io.as_grey`).
    out : str or Path, optional
        the run directory (default ``runs/<image>-analysis-<date-time>``).
    pixel_size : float, optional
        side of a pixel (m); 50 µm if not given (the reference study's).
    options : AnalysisOptions, optional
        the analysis's options; or give them by name in `option_values`
        (``min_crack_length=2e-3``, ``threshold=Otsu()``...), not both.
    seed : int
        the seed of the Monte Carlo draws (KS p-value, bootstrap).
    max_pixels, page : int, optional
        the largest image read, and the page of a multi-page file.
    inputs : tuple of paths
        files the run directory must not hold (the image is one).
    metadata : dict, optional
        entries added to ``summary.json`` (they replace the function's own).

    The returned :class:`Run`'s ``outcome`` is the
    :class:`~beamparticle.imaging.pipeline.CrackAnalysis` (masks, skeleton, regions).
    """
    from beamparticle.imaging.io import MAX_PIXELS, read_image
    from beamparticle.imaging.pipeline import DEFAULT_PIXEL_SIZE, AnalysisOptions, analyze_cracks
    from beamparticle.io import RunDirectory

    started = time.perf_counter()
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"expected a non-negative integer, got {seed!r}", key="seed")
    if options is not None and (option_values or pixel_size is not None):
        raise InputError(
            "expected the options either as AnalysisOptions or by name, got both", key="options"
        )
    # given: a pixel size by name, or options (which hold the one chosen)
    given = options is not None or pixel_size is not None
    if options is None:
        options = AnalysisOptions(
            pixel_size=DEFAULT_PIXEL_SIZE if pixel_size is None else pixel_size, **option_values
        )
    file = None if isinstance(image, np.ndarray) else Path(image)
    if file is not None:
        limit = MAX_PIXELS if max_pixels is None else max_pixels
        grey = read_image(file, max_pixels=limit, page=page)
        inputs = (*inputs, file)
    else:
        from beamparticle.imaging.io import as_grey

        grey = as_grey(image)
    # the crop and the sizes against the image, before anything is created
    options.check_image(grey.shape)
    stem = file.stem if file is not None else "image"
    target = (
        Path(out)
        if out is not None
        else Path("runs") / f"{stem}-analysis-{time.strftime('%Y%m%d-%H%M%S')}"
    )
    with RunDirectory.create(target, overwrite=overwrite, inputs=inputs) as run_dir:
        with _progress(progress) as reporter:
            analysis = analyze_cracks(
                grey, options, rng=np.random.default_rng(seed), progress=reporter
            )
        recorded = {
            "command": "analyze-image",
            "image": str(file.absolute()) if file is not None else None,
            "page": page,
            "pixel_size_given": given,
            "seed": seed,
            "wall_time_s": time.perf_counter() - started,
            **(metadata or {}),
        }
        analysis.save(run_dir.staging, figures=figures, metadata=recorded)
    import json

    final = Path(run_dir.final)
    summary = json.loads((final / "summary.json").read_text())
    return Run(path=final, summary=summary, outcome=analysis)
