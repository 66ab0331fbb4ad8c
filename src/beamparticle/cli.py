"""The ``beamparticle`` command line: a thin layer over the library.

Every error caused by the user (bad study file, option or image) is printed as one
line on standard error and ends the command with exit code 2, without a traceback.
"""

from __future__ import annotations

import os

# One BLAS thread: the solvers do many small dense operations, which a second OpenBLAS
# thread slows down by orders of magnitude on a loaded 2-core machine (measured: a
# 15,000-element dot product 4 us with one thread, 16 ms with two). Set before numpy loads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Annotated  # noqa: E402

import typer  # noqa: E402

from beamparticle.errors import ComputationError, InputError  # noqa: E402
from beamparticle.terminal import (  # noqa: E402
    EXIT_COMPUTATION_ERROR,
    EXIT_INPUT_ERROR,
    Interrupted,
    RichProgress,
    configure_logging,
    fail,
)

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    help="Drying shrinkage cracking of concrete: beam-particle lattice + FE drying.",
)


def _print_version(value: bool) -> None:
    if value:
        from beamparticle.info import version_line

        typer.echo(version_line())
        raise typer.Exit()


@app.callback()
def _global_options(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_print_version, is_eager=True, help="print the version and exit"
        ),
    ] = False,
) -> None:
    pass


def _default_out(study: str, source: Path) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{source.stem}-{stamp}"


def _in_file(source: Path, error: Exception) -> str:
    """The message of `error`, naming the study file `source` if it does not yet."""
    message = str(error)
    return message if message.startswith(str(source)) else f"{source}: {message}"


@app.command()
def run(
    study_file: Annotated[Path, typer.Argument(help="study file (TOML, SI units)")],
    out: Annotated[
        Path | None,
        typer.Option("--out", help="run directory to create [default: runs/FILE-DATE-TIME]"),
    ] = None,
    seed: Annotated[int | None, typer.Option("--seed", help="replace the study's seed")] = None,
    quick: Annotated[
        bool,
        typer.Option(
            "--quick",
            help="a small, fast version: coarser cells or elements, fewer steps "
            "(summary.json records the config as run)",
        ),
    ] = False,
    overwrite: Annotated[
        bool,
        typer.Option(
            "--overwrite",
            help="replace the files of an earlier run in --out (refused if it holds others)",
        ),
    ] = False,
    max_cells: Annotated[
        int, typer.Option("--max-cells", help="largest lattice allowed (cells)")
    ] = 2_000_000,
    max_elements: Annotated[
        int, typer.Option("--max-elements", help="largest finite element mesh allowed")
    ] = 2_000_000,
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="log progress")] = False,
) -> None:
    """Run the study described by STUDY_FILE and write its run directory.

    The file's `study` key names the study: drying, drying_damage, lattice_elastic,
    mazars_bending, mazars_uniaxial, surface_cracking, three_point_bending,
    uniaxial_tension. The run directory appears whole or not at all.
    """
    from beamparticle import api

    configure_logging(verbose)
    if seed is not None and seed < 0:
        fail(f"--seed: expected a non-negative integer, got {seed}")
    for name, value in (("--max-cells", max_cells), ("--max-elements", max_elements)):
        if value < 1:
            fail(f"{name}: expected a positive integer, got {value}")
    target = None
    try:
        config = api.load(study_file, {"seed": seed} if seed is not None else None)
        target = out or _default_out(config.study, study_file)
        outcome = api.run(
            config,
            target,
            quick=quick,
            overwrite=overwrite,
            max_cells=max_cells,
            max_elements=max_elements,
            inputs=(study_file,),
        )
    except InputError as error:
        # a refused --out is named alone: the study file is not at fault
        fail(str(error) if error.key == str(target) else _in_file(study_file, error))
    except ComputationError as error:
        typer.echo(f"error: {_in_file(study_file, error)} (nothing was written)", err=True)
        raise typer.Exit(EXIT_COMPUTATION_ERROR) from None
    results = outcome.results
    typer.echo(f"{config.study}: results in {outcome.path}")
    for key, value in results.items():
        if isinstance(value, (int, float, str)) or value is None:
            typer.echo(
                f"  {key} = {value:.6g}" if isinstance(value, float) else f"  {key} = {value}"
            )


@app.command()
def info() -> None:
    """Print the package, Python and dependency versions and the solver backends."""
    from beamparticle.info import versions
    from beamparticle.lattice.backends import available_backends

    for name, version in versions().items():
        typer.echo(f"{name:14s} {version or 'not installed'}")
    backends = available_backends()
    typer.echo(f"{'backends':14s} {', '.join(backends)} (auto: {backends[0]})")


@app.command()
def calibrate(
    out: Annotated[Path, typer.Option("--out", help="CSV table to write")] = Path(
        "calibration_table.csv"
    ),
    meshes: Annotated[int, typer.Option("--meshes", help="random meshes per point")] = 6,
    min_distance_factor: Annotated[
        float, typer.Option("--min-distance-factor", help="seed minimum distance / cell size")
    ] = 0.7,
    cell_size: Annotated[float, typer.Option("--cell-size", help="m")] = 0.002,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace --out")] = False,
) -> None:
    """Identify the lattice calibration table (nu and E/E_b against alpha) by virtual tests."""
    from beamparticle.lattice.calibration import check_table_target
    from beamparticle.lattice.homogenization import identify_calibration_table

    try:
        check_table_target(out, overwrite=overwrite)  # before any computation
    except InputError as error:
        fail(str(error))
    if meshes < 2:
        fail(f"--meshes: expected at least 2, got {meshes}")
    if not 0 < min_distance_factor <= 0.8:
        fail(f"--min-distance-factor: expected a value in (0, 0.8], got {min_distance_factor}")
    if not 0 < cell_size <= 0.01:
        fail(f"--cell-size: expected a value in (0, 0.01] m, got {cell_size}")
    cells = 0.1 * 0.1 / cell_size**2  # the 0.1 x 0.1 m specimen of the virtual tests
    if cells > 2e6:
        fail(
            f"--cell-size: {cell_size:g} m gives about {cells:.3g} cells per mesh, more than "
            "2e+06: choose a coarser cell"
        )
    try:
        with RichProgress() as progress:
            table = identify_calibration_table(
                seeds=range(100, 100 + meshes),
                cell_size=cell_size,
                min_distance_factor=min_distance_factor,
                progress=progress,
            )
    except InputError as error:
        fail(str(error))
    staged = out.with_name(out.name + ".partial")
    table.save(staged)
    staged.replace(out)
    typer.echo(f"calibration table written to {out}")


_REGISTERED: list[str] = []


def full_app() -> typer.Typer:
    """Return the application with every command, those of :mod:`beamparticle.commands`
    too (registered on demand: their modules load the imaging pipeline and dask,
    seconds of imports that `run` does not need)."""
    if not _REGISTERED:
        from beamparticle.commands.analyze_image import analyze_image
        from beamparticle.commands.campaign import campaign
        from beamparticle.commands.compare_cracks import compare_cracks
        from beamparticle.commands.train_segmenter import train_segmenter

        app.command("analyze-image")(analyze_image)
        app.command("campaign")(campaign)
        app.command("compare-cracks")(compare_cracks)
        app.command("train-segmenter")(train_segmenter)
        _REGISTERED.extend(["analyze-image", "campaign", "compare-cracks", "train-segmenter"])
    return app


def _needs_all_commands(args: list[str]) -> bool:
    """Whether the command line `args` may reach a command registered on demand."""
    words = [arg for arg in args if not arg.startswith("-")]
    return not words or words[0] not in ("run", "info", "calibrate") or "--help" in args


def _interrupt(signum, frame) -> None:
    raise Interrupted(signum)


def _click_exceptions() -> tuple[tuple[type, ...], tuple[type, ...]]:
    """The usage-error and abort classes of click, and of the click typer vendors."""
    import click

    usage, aborts = [click.exceptions.UsageError], [click.exceptions.Abort, typer.Abort]
    try:
        from typer._click import exceptions as vendored
    except ImportError:  # a typer that uses click itself
        pass
    else:
        usage.append(vendored.UsageError)
        aborts.extend(getattr(vendored, name) for name in ("Abort",) if hasattr(vendored, name))
    return tuple(usage), tuple(aborts)


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``beamparticle`` command.

    Usage errors (an unknown option, a value of the wrong type) end in one line, exit 2;
    Ctrl-C, SIGTERM (a batch scheduler's time limit) and SIGHUP (a closed terminal) end
    the command with nothing written, exit ``128 + signal``.
    """
    import signal

    usage_errors, aborts = _click_exceptions()
    for number in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(number, _interrupt)
    args = sys.argv[1:] if argv is None else list(argv)
    command = full_app() if _needs_all_commands(args) else app
    try:
        code = command(args=args, prog_name="beamparticle", standalone_mode=False)
    except usage_errors as error:
        typer.echo(f"error: {error.format_message()}", err=True)
        sys.exit(EXIT_INPUT_ERROR)
    except InputError as error:  # raised outside a command's own handling
        typer.echo(f"error: {error}", err=True)
        sys.exit(EXIT_INPUT_ERROR)
    except (KeyboardInterrupt, *aborts):
        typer.echo("interrupted: nothing written", err=True)
        sys.exit(128 + signal.SIGINT)
    except Interrupted as interrupted:
        typer.echo("interrupted: nothing written", err=True)
        sys.exit(128 + interrupted.signum)
    sys.exit(code or 0)


if __name__ == "__main__":
    main()
