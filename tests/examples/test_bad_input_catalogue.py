"""A catalogue of bad input, walked through the command line.

Every entry of :data:`CATALOGUE` ends the same way: exit code 2, one line on standard
error naming the file, key or address and what was expected, no traceback, and every
file of the folder as it was (nothing of the user's removed or changed, nothing
half-written, nothing created). A new command, key or file is one line: an id, the
command (a function that writes its files into the folder and returns the arguments,
run there) and the texts its line must hold.

:data:`NEVER_IGNORED` holds the keys a study takes but does not use: each is refused,
or changes the result, never ignored.
"""

from __future__ import annotations

import hashlib
import http.server
import json
import os
import socket
import threading
import time
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import tifffile
from PIL import Image

from tests.campaign_helpers import SMALL_BENDING, TWO_CASES, write_campaign
from tests.cli_helpers import EXAMPLES, beamparticle_in_process
from tests.examples.test_bad_inputs import BYTES, OPTIONS, STUDY_FILES, with_section
from tests.image_files import LARGE

ELASTIC = 'study = "lattice_elastic"\n'
CAMPAIGN = TWO_CASES.format(realizations=2)
CALIBRATION = """
[calibration]
case = "{case}"
[calibration.targets]
peak_force = 100.0
[calibration.models.lattice]
peak_force = {{ key = "{key}" }}
"""


@dataclass(frozen=True)
class Bad:
    """A bad input: `command(folder, stack)` writes its files into `folder` (the command
    runs there) and returns the command's arguments; `stack` closes what it starts (a
    listener). The one line of error holds every text of `needles`."""

    id: str
    command: Callable[[Path, ExitStack], list]
    needles: tuple[str, ...]
    seconds: float = 15.0  # the command ends within this


# ----------------------------------------------------------------- builders
def study(text: str | bytes, *options) -> Callable:
    """`beamparticle run bad.toml --out out OPTIONS` with the study file `text`."""

    def command(folder: Path, stack) -> list:
        path = folder / "bad.toml"
        path.write_bytes(text) if isinstance(text, bytes) else path.write_text(text)
        return ["run", "bad.toml", "--out", "deep/out", *options]

    return command


def earlier_run(folder: Path, name: str, files=("summary.json", "tables/a.csv")) -> Path:
    """A run directory written by this program (with its manifest of `files`)."""
    from beamparticle.io import RunDirectory

    with RunDirectory.create(folder / name) as run_dir:
        for file in files:
            run_dir.path(file).write_text(f"{file} of the earlier run\n")
    return folder / name


def with_files(*names: str) -> Callable[[Path], None]:
    """Write the user's files `names` (a trailing '/' makes a directory with a file)."""

    def write(directory: Path) -> None:
        for name in names:
            if name.endswith("/"):
                (directory / name).mkdir(parents=True)
                (directory / name / "plot.png").write_bytes(b"the user's plot")
            else:
                (directory / name).write_text("the user's notes\n")

    return write


def rerun(*arguments, added=None, run="R", manifest=True) -> Callable:
    """`arguments` (``{run}`` replaced) after an earlier run into `run`, to which the
    user `added` files; without `manifest` the run is one of an earlier version."""

    def command(folder: Path, stack) -> list:
        directory = earlier_run(folder, run)
        if not manifest:
            marker = directory / ".beamparticle-run"
            data = json.loads(marker.read_text())
            del data["files"]
            marker.write_text(json.dumps(data))
        (added or with_files())(directory)
        (folder / "study.toml").write_text((EXAMPLES / "mazars_uniaxial.toml").read_text())
        grid_image(folder / "photo.png")
        return [str(a).format(run=run) for a in arguments]

    return command


def grid_image(path: Path, pages: int = 1) -> Path:
    """A 200 x 160 px grid of dark cracks (a TIFF of `pages` pages, the first blank)."""
    grey = np.full((160, 200), 200, np.uint8)
    grey[:, 19::30] = grey[19::30, :] = 50
    if pages > 1:
        pixels = np.stack([np.full_like(grey, 200), *[grey] * (pages - 1)])
        tifffile.imwrite(path, pixels, photometric="minisblack")
    else:
        Image.fromarray(grey).save(path)
    return path


def image(write: Callable[[Path], object], name: str, *options) -> Callable:
    """`beamparticle analyze-image NAME --out out OPTIONS` after ``write(folder / name)``."""

    def command(folder: Path, stack) -> list:
        write(folder / name)
        return ["analyze-image", name, "--out", "out", *options]

    return command


def train(write: Callable[[Path], object], *files: str, out: str = "s.segmenter") -> Callable:
    """`beamparticle train-segmenter FILES --out OUT` after ``write(folder)``."""

    def command(folder: Path, stack) -> list:
        write(folder)
        return ["train-segmenter", *files, "--out", out]

    return command


def grid_labels(path: Path) -> None:
    """The labels of :func:`grid_image`: its dark lines black, the rest white."""
    labels = np.full((160, 200), 255, dtype=np.uint8)
    labels[:, 19::30] = labels[19::30, :] = 0
    Image.fromarray(labels).save(path)


def regions(*radii: str) -> Callable[[Path], None]:
    """Write a ``regions.csv`` whose radius column holds `radii` (text as written)."""

    def write(path: Path) -> None:
        path.write_text(
            "label,equivalent_radius_m\n" + "".join(f"{k},{r}\n" for k, r in enumerate(radii))
        )

    return write


GOOD_RADII = ("0.001", "0.002", "0.0015", "0.003")


def compare(write_a, *options, b="b.csv") -> Callable:
    """`beamparticle compare-cracks a.csv b.csv --out out OPTIONS` after writing them."""

    def command(folder: Path, stack) -> list:
        if write_a is not None:
            write_a(folder / "a.csv")
        regions(*GOOD_RADII)(folder / "b.csv")
        return ["compare-cracks", "a.csv", b, "--out", "out", *options]

    return command


def campaign(text: str, *options, before: Callable[[Path], object] | None = None) -> Callable:
    """`beamparticle campaign campaign.toml --out out OPTIONS` with the campaign `text`."""

    def command(folder: Path, stack) -> list:
        write_campaign(folder, text)
        if before is not None:
            before(folder)
        return ["campaign", "campaign.toml", "--out", "out", *options]

    return command


def stored_campaign(folder: Path) -> Path:
    """``out/campaign.json`` of the campaign in `folder`, as a started campaign leaves it."""
    from beamparticle.campaigns.resolve import load_campaign
    from beamparticle.campaigns.resume import prepare_output

    prepare_output(load_campaign(folder / "campaign.toml"), folder / "out", resume=False)
    return folder / "out" / "campaign.json"


def stored(content: str | None) -> Callable[[Path], None]:
    """``out/campaign.json`` replaced by `content` (None: a directory)."""

    def write(folder: Path) -> None:
        path = stored_campaign(folder)
        if content is None:
            path.unlink()
            path.mkdir()
            (path / "x").write_text("x")
        else:
            path.write_text(content)

    return write


def truncated(folder: Path) -> None:
    path = stored_campaign(folder)
    path.write_text(path.read_text()[:100])


def unwritable(folder: Path) -> None:
    if os.geteuid() == 0:
        pytest.skip("root writes into any directory")
    (folder / "out").mkdir(mode=0o555)


def campaign_inside_out(folder: Path, stack) -> list:
    """A campaign resumed with its own files moved into its output directory."""
    write_campaign(folder, CAMPAIGN)
    stored_campaign(folder)
    for name in ("campaign.toml", "small_bending.toml"):
        (folder / name).rename(folder / "out" / name)
    return ["campaign", "out/campaign.toml", "--out", "out", "--resume"]


def not_a_run(folder: Path, stack) -> list:
    """`run --overwrite` into a directory of the user's."""
    (folder / "mine").mkdir()
    with_files("notes.txt")(folder / "mine")
    return ["run", EXAMPLES / "mazars_uniaxial.toml", "--out", "mine", "--overwrite"]


def compare_stacks(folder: Path, stack) -> list:
    grid_image(folder / "s.tif", pages=2)
    return ["compare-cracks", "s.tif", "s.tif", "--out", "out"]


def scheduler(serve: Callable[[socket.socket], None] | None, scheme: str = "tcp") -> Callable:
    """`beamparticle campaign ... --scheduler SCHEME://127.0.0.1:PORT`, a listener on the
    port that `serve` answers each connection with (None: nothing listens there)."""

    def command(folder: Path, stack: ExitStack) -> list:
        write_campaign(folder, CAMPAIGN)
        listener = socket.create_server(("127.0.0.1", 0))
        port = listener.getsockname()[1]
        stack.callback(listener.close)
        if serve is None:
            listener.close()
        else:
            threading.Thread(target=_accept, args=(listener, serve), daemon=True).start()
        return [
            "campaign",
            "campaign.toml",
            "--out",
            "out",
            "--scheduler",
            f"{scheme}://127.0.0.1:{port}",
        ]

    return command


def _accept(listener: socket.socket, serve) -> None:
    connections = []
    while True:
        try:
            connection, _ = listener.accept()
        except OSError:  # closed at the end of the test
            for connection in connections:
                connection.close()
            return
        connections.append(connection)
        serve(connection)


def silent(connection: socket.socket) -> None:
    """Accept, then say nothing."""


def sends_bytes(connection: socket.socket) -> None:
    """Send bytes on connect that dask reads as a frame length of exabytes."""
    connection.sendall(b"\xff" * 64)


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:  # the command's standard error is checked
        pass


def http_server() -> Callable:
    """`python -m http.server` on 127.0.0.1 (its handler, in a thread of the test)."""

    def command(folder: Path, stack: ExitStack) -> list:
        write_campaign(folder, CAMPAIGN)
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), QuietHandler)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        stack.callback(server.server_close)
        stack.callback(server.shutdown)
        port = server.server_address[1]
        return [
            "campaign",
            "campaign.toml",
            "--out",
            "out",
            "--scheduler",
            f"tcp://127.0.0.1:{port}",
        ]

    return command


# ----------------------------------------------------------------- the catalogue
CATALOGUE = [
    # run: every earlier bad study file and option (tests/examples/test_bad_inputs.py)
    *(
        Bad(f"run-{case}", study(BYTES.get(case, text)), (needle or "", "bad.toml"))
        for case, text, needle in STUDY_FILES
    ),
    *(
        Bad(f"run-option-{case}", study(ELASTIC, *arguments), (needle,))
        for case, arguments, needle in OPTIONS
    ),
    Bad(
        "run-out-is-a-file",
        rerun("run", "study.toml", "--out", "study.toml"),
        ("study.toml: expected a directory",),
    ),
    # run --overwrite: only the files of the earlier run, never the user's or an input
    Bad(
        "run-overwrite-foreign-files",
        rerun(
            "run",
            "study.toml",
            "--out",
            "{run}",
            "--overwrite",
            added=with_files("my_notes.txt", "my_plots/"),
        ),
        (
            "R: holds files the earlier run did not write (my_notes.txt, my_plots/)",
            "nothing was removed",
        ),
    ),
    Bad(
        "run-overwrite-foreign-file-deep",
        rerun(
            "run",
            "study.toml",
            "--out",
            "{run}",
            "--overwrite",
            added=with_files("tables/mine.csv"),
        ),
        ("R: holds files the earlier run did not write (tables/mine.csv)",),
    ),
    Bad(
        "run-overwrite-earlier-version",
        rerun("run", "study.toml", "--out", "{run}", "--overwrite", manifest=False),
        ("R: is a run of an earlier version", "remove the directory yourself"),
    ),
    Bad("run-overwrite-not-a-run", not_a_run, ("mine: is not a beamparticle run",)),
    Bad(
        "run-overwrite-its-study-file",
        rerun(
            "run",
            "{run}/s.toml",
            "--out",
            "{run}",
            "--overwrite",
            added=lambda d: (d / "s.toml").write_text(ELASTIC),
        ),
        ("R: holds an input of this command (R/s.toml)",),
    ),
    Bad(
        "run-unused-density",
        study(ELASTIC + "[material]\ndensity = 1000.0\n"),
        ("bad.toml: material.density: expected no density",),
    ),
    # analyze-image: sizes from the header, pages, inputs
    *(
        Bad(
            f"image-large{suffix}",
            image(lambda p, f=write: f(p, 20000, 20000), f"huge{suffix}"),
            (f"huge{suffix}: the image is 20000 x 20000 pixels", "--max-pixels"),
            seconds=10,
        )
        for suffix, write in LARGE.items()
    ),
    Bad(
        "image-above-a-lowered-limit",
        image(grid_image, "grid.png", "--max-pixels", "1000"),
        ("grid.png: the image is 200 x 160 pixels", "limit of 1e+03"),
    ),
    Bad(
        "image-max-pixels-zero",
        image(grid_image, "grid.png", "--max-pixels", "0"),
        ("--max-pixels: expected a positive number",),
    ),
    Bad(
        "image-multi-page",
        image(lambda p: grid_image(p, pages=3), "stack.tif"),
        ("stack.tif: holds 3 pages", "--page (0 to 2)"),
    ),
    Bad(
        "image-page-beyond",
        image(lambda p: grid_image(p, pages=3), "stack.tif", "--page", "3"),
        ("stack.tif: --page: expected 0 to 2",),
    ),
    Bad(
        "image-page-of-one",
        image(grid_image, "grid.png", "--page", "1"),
        ("grid.png: --page: expected 0 to 0",),
    ),
    Bad("image-missing", image(lambda p: None, "nope.png"), ("nope.png: cannot read the image",)),
    Bad(
        "image-missing-no-suffix",
        image(lambda p: None, "nope"),
        ("nope: no such file or directory",),
    ),
    Bad(
        "image-empty",
        image(lambda p: p.write_bytes(b""), "empty.tif"),
        ("empty.tif: the image file is empty",),
    ),
    Bad(
        "image-text",
        image(lambda p: p.write_text("not an image"), "text.jpeg"),
        ("text.jpeg: cannot decode the image",),
    ),
    Bad(
        "image-folder",
        image(lambda p: p.mkdir(), "folder.png"),
        ("folder.png: expected an image file",),
    ),
    Bad(
        "image-gif",
        image(lambda p: p.write_bytes(b"GIF89a"), "cracks.gif"),
        ("cracks.gif: expected a PNG, JPEG or TIFF",),
    ),
    Bad(
        "image-overwrite-its-input",
        rerun(
            "analyze-image",
            "{run}/photo.png",
            "--out",
            "{run}",
            "--overwrite",
            added=lambda d: grid_image(d / "photo.png"),
        ),
        ("R: holds an input of this command (R/photo.png)",),
    ),
    Bad(
        "image-overwrite-foreign-file",
        rerun(
            "analyze-image",
            "photo.png",
            "--out",
            "{run}",
            "--overwrite",
            added=with_files("notes.txt"),
        ),
        ("R: holds files the earlier run did not write (notes.txt)",),
    ),
    # analyze-image: the face, the segmenter
    Bad(
        "image-face-mask-missing",
        image(grid_image, "grid.png", "--face", "nomask.png"),
        ("nomask.png: cannot read the image",),
    ),
    Bad(
        "image-face-mask-of-another-size",
        image(
            lambda p: (
                grid_image(p),
                Image.fromarray(np.full((10, 12), 255, np.uint8)).save(p.parent / "mask.png"),
            ),
            "grid.png",
            "--face",
            "mask.png",
        ),
        ("--face: expected a face mask of the image's size",),
    ),
    Bad(
        "image-segmenter-not-one",
        image(
            lambda p: (grid_image(p), (p.parent / "notes.segmenter").write_text("notes")),
            "grid.png",
            "--segmenter",
            "notes.segmenter",
        ),
        ("notes.segmenter: expected a segmenter file",),
    ),
    Bad(
        "image-segmenter-and-threshold",
        image(grid_image, "grid.png", "--segmenter", "x.segmenter", "--threshold", "otsu"),
        ("--segmenter: expected either --segmenter or --threshold",),
    ),
    Bad(
        "image-min-crack-length-negative",
        image(grid_image, "grid.png", "--min-crack-length", "-1e-3"),
        ("--min-crack-length: expected a non-negative",),
    ),
    # train-segmenter
    Bad(
        "train-odd-files",
        train(lambda d: grid_image(d / "grid.png"), "grid.png"),
        ("IMAGE LABELS: expected IMAGE LABELS pairs",),
    ),
    Bad(
        "train-labels-of-another-size",
        train(
            lambda d: (
                grid_image(d / "grid.png"),
                Image.fromarray(np.zeros((10, 12), np.uint8)).save(d / "labels.png"),
            ),
            "grid.png",
            "labels.png",
        ),
        ("labels.png: expected labels of the photograph's size",),
    ),
    Bad(
        "train-labels-of-one-class",
        train(
            lambda d: (
                grid_image(d / "grid.png"),
                Image.fromarray(np.zeros((160, 200), np.uint8)).save(d / "labels.png"),
            ),
            "grid.png",
            "labels.png",
        ),
        ("labels.png: expected pixels of both classes",),
    ),
    Bad(
        "train-out-is-an-input",
        train(lambda d: grid_image(d / "grid.png"), "grid.png", "grid.png", out="grid.png"),
        ("grid.png: is an input of this command",),
    ),
    Bad(
        "train-out-not-a-segmenter",
        train(
            lambda d: (
                grid_image(d / "grid.png"),
                grid_labels(d / "labels.png"),
                (d / "notes.txt").write_text("mine"),
            ),
            "grid.png",
            "labels.png",
            "--overwrite",
            out="notes.txt",
        ),
        ("notes.txt: exists and is not a segmenter file",),
    ),
    Bad(
        "train-out-exists",
        train(
            lambda d: (
                grid_image(d / "grid.png"),
                grid_labels(d / "labels.png"),
                (d / "old.segmenter").write_text("x"),
            ),
            "grid.png",
            "labels.png",
            out="old.segmenter",
        ),
        ("old.segmenter: exists: --overwrite",),
    ),
    Bad(
        "train-held-out-one",
        train(
            lambda d: (grid_image(d / "grid.png"), grid_labels(d / "labels.png")),
            "grid.png",
            "labels.png",
            "--held-out",
            "1",
        ),
        ("--held-out: expected 0 <= held-out share < 1",),
    ),
    # compare-cracks
    Bad(
        "compare-its-own-input",
        rerun(
            "compare-cracks",
            "{run}",
            "{run}",
            "--out",
            "{run}",
            "--overwrite",
            added=lambda d: regions(*GOOD_RADII)(d / "regions.csv"),
        ),
        ("R: holds an input of this command (R)",),
    ),
    Bad(
        "compare-radius-text",
        compare(regions("0.001", "abc", "0.002")),
        ("a.csv: row 3: expected a positive, finite equivalent_radius_m, got 'abc'",),
    ),
    Bad(
        "compare-radius-nan",
        compare(regions("0.001", "0.002", "nan", "0.003")),
        ("a.csv: row 4: expected a positive, finite", "got 'nan'"),
    ),
    Bad(
        "compare-radius-inf",
        compare(regions("inf", "0.002", "0.003")),
        ("a.csv: row 2:", "got 'inf'"),
    ),
    Bad(
        "compare-radius-negative",
        compare(regions("0.001", "-0.002", "0.003")),
        ("a.csv: row 3:", "got '-0.002'"),
    ),
    Bad(
        "compare-radius-empty", compare(regions("0.001", "", "0.003")), ("a.csv: row 3:", "got ''")
    ),
    Bad(
        "compare-too-few",
        compare(regions("0.001", "0.002")),
        ("a.csv: expected at least 3 closed regions, got 2",),
    ),
    Bad(
        "compare-no-column",
        compare(lambda p: p.write_text("label,radius\n1,2\n")),
        ("a.csv: expected a column equivalent_radius_m",),
    ),
    Bad("compare-missing-table", compare(None), ("a.csv: no such file or directory",)),
    Bad(
        "compare-missing-run",
        compare(regions(*GOOD_RADII), b="nope"),
        ("nope: no such file or directory",),
    ),
    Bad(
        "compare-pixel-size-nan",
        compare(regions(*GOOD_RADII), "--pixel-size", "nan"),
        ("--pixel-size: expected a pixel side",),
    ),
    Bad(
        "compare-pixel-size-zero",
        compare(regions(*GOOD_RADII), "--pixel-size", "0"),
        ("--pixel-size: expected a pixel side",),
    ),
    Bad(
        "compare-multi-page",
        compare_stacks,
        ("s.tif: holds several pages", "analyze-image --page"),
    ),
    # campaign files (the first two from tests/unit/campaigns/test_campaign_bad_files.py)
    Bad(
        "campaign-no-realization",
        campaign(CAMPAIGN.replace("realizations = 2", "realizations = 0")),
        ("campaign.toml: realizations:",),
    ),
    Bad(
        "campaign-unknown-case",
        campaign(CAMPAIGN + CALIBRATION.format(key="failure.critical_strain", case="nope")),
        ("calibration.case: expected one of plain, notched",),
    ),
    Bad(
        "campaign-unknown-study-of-a-base",
        campaign(
            CAMPAIGN.replace("small_bending.toml", "bad_base.toml"),
            before=lambda f: (f / "bad_base.toml").write_text(
                SMALL_BENDING.replace("three_point_bending", "nope")
            ),
        ),
        ("campaign.toml: models.lattice.base: ", "bad_base.toml: study: expected one of"),
    ),
    Bad(
        "campaign-calibrated-integer",
        campaign(CAMPAIGN + CALIBRATION.format(key="failure.teeth", case="plain")),
        (
            "calibration.models.lattice.peak_force: expected a positive number",
            "not an integer",
            "'failure.teeth' = None",
        ),
    ),
    Bad(
        "campaign-resume-nothing",
        campaign(CAMPAIGN, "--resume"),
        ("out: --resume: the directory does not exist", "no campaign to resume"),
    ),
    Bad(
        "campaign-resume-empty",
        campaign(CAMPAIGN, "--resume", before=lambda f: (f / "out").mkdir()),
        ("out: --resume: the directory is empty",),
    ),
    Bad(
        "campaign-resume-truncated",
        campaign(CAMPAIGN, "--resume", before=truncated),
        ("out/campaign.json: cannot read the stored campaign (not valid JSON)",),
    ),
    Bad(
        "campaign-resume-a-directory",
        campaign(CAMPAIGN, "--resume", before=stored(None)),
        ("out/campaign.json: cannot read the stored campaign (Is a directory)",),
    ),
    Bad(
        "campaign-resume-wrong-shape",
        campaign(CAMPAIGN, "--resume", before=stored("[1, 2, 3]")),
        ("out/campaign.json: expected the resolved campaign",),
    ),
    Bad(
        "campaign-resume-other-object",
        campaign(CAMPAIGN, "--resume", before=stored('{"a": 1}')),
        ("out/campaign.json: expected the resolved campaign",),
    ),
    Bad(
        "campaign-resume-its-input-inside",
        campaign_inside_out,
        ("out: holds an input of the campaign (out/campaign.toml, out/small_bending.toml)",),
    ),
    Bad(
        "campaign-out-unwritable",
        campaign(CAMPAIGN, before=unwritable),
        ("out: cannot write there",),
    ),
    Bad(
        "campaign-out-is-a-file",
        campaign(CAMPAIGN, before=lambda f: (f / "out").write_text("mine")),
        ("out: expected a directory, found a file",),
    ),
    Bad(
        "campaign-workers-10000",
        campaign(CAMPAIGN, "--workers", "10000"),
        ("--workers: expected 1 to", "the cores available", "got 10000"),
    ),
    Bad(
        "campaign-workers-zero",
        campaign(CAMPAIGN, "--workers", "0"),
        ("--workers: expected 1 to",),
    ),
    # --scheduler: listeners of this test on 127.0.0.1, each refused within 15 s
    Bad(
        "scheduler-refused",
        scheduler(None),
        ("--scheduler: tcp://127.0.0.1:", "nothing listens there"),
    ),
    Bad(
        "scheduler-silent",
        scheduler(silent),
        ("--scheduler: tcp://127.0.0.1:", "sent no dask handshake within 10 s"),
    ),
    Bad(
        "scheduler-http",
        http_server(),
        ("--scheduler: tcp://127.0.0.1:", "is it a dask scheduler?"),
    ),
    Bad(
        "scheduler-bytes-on-connect",
        scheduler(sends_bytes),
        ("--scheduler: tcp://127.0.0.1:", "not in dask's protocol"),
    ),
    Bad(
        "scheduler-tls-without-security",
        scheduler(silent, scheme="tls"),
        ("--scheduler: tls://127.0.0.1:", "needs a dask security configuration"),
    ),
    Bad(
        "scheduler-no-port",
        campaign(CAMPAIGN, "--scheduler", "tcp://127.0.0.1"),
        ("--scheduler: expected an address such as tcp://HOST:PORT",),
    ),
    Bad(
        "scheduler-unknown-scheme",
        campaign(CAMPAIGN, "--scheduler", "udp://127.0.0.1:8786"),
        ("--scheduler: expected an address",),
    ),
    Bad(
        "scheduler-and-workers",
        campaign(CAMPAIGN, "--scheduler", "tcp://127.0.0.1:9", "--workers", "1"),
        ("--workers: not with --scheduler",),
    ),
]


def snapshot(folder: Path) -> dict[str, str]:
    """Every entry under `folder` (hidden ones too): a digest of each file, its mode, and
    each directory."""
    found = {}
    for path in sorted(folder.rglob("*")):
        name = str(path.relative_to(folder))
        if path.is_dir() and not path.is_symlink():
            found[name] = f"directory {path.stat().st_mode:o}"
        else:
            found[name] = hashlib.sha256(path.read_bytes()).hexdigest()
    return found


@pytest.mark.parametrize("bad", CATALOGUE, ids=[bad.id for bad in CATALOGUE])
def test_bad_input_is_one_line_exit_2_and_changes_nothing(tmp_path, bad):
    with ExitStack() as stack:
        arguments = bad.command(tmp_path, stack)
        before = snapshot(tmp_path)
        started = time.perf_counter()
        result = beamparticle_in_process(*arguments, cwd=tmp_path)
        seconds = time.perf_counter() - started
    assert result.returncode == 2, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ") and len(lines[0]) < 500, lines[0]
    for needle in bad.needles:
        assert needle in lines[0], lines[0]
    assert snapshot(tmp_path) == before  # nothing removed, changed, created, half-written
    assert seconds < bad.seconds


def test_the_catalogue_ids_are_unique():
    ids = [bad.id for bad in CATALOGUE]
    assert len(ids) == len(set(ids))


# ----------------------------------------------------------------- keys never ignored
SMALL_SURFACE = """\
study = "surface_cracking"
[surface]
width = 0.02
height = 0.02
[lattice]
cell_size = 0.001
[drying]
shrinkage_coefficient = 4e-3
duration = 2592000.0
[output]
times = [2592000.0]
analyze = "final"
ks_samples = 0
"""


@dataclass(frozen=True)
class Unused:
    """A key set in a study that does not use it: refused naming the key (`refused`), or,
    if it is used after all, a run whose results differ from the same study without it."""

    id: str
    base: str
    lines: dict[str, str]  # section -> lines added to it
    refused: str | None = None


IGNORED_NOW_REFUSED = [
    Unused("density-elastic", ELASTIC, {"material": "density = 1000.0"}, "material.density"),
    Unused(
        "density-tension",
        'study = "uniaxial_tension"\n',
        {"material": "density = 1000.0"},
        "material.density",
    ),
    Unused(
        "density-material-point",
        'study = "mazars_uniaxial"\n',
        {"material": "density = 0.0"},
        "material.density",
    ),
    Unused(
        "density-drying-damage",
        'study = "drying_damage"\n',
        {"material": "density = 1.0"},
        "material.density",
    ),
    Unused(
        "sawtooth-of-elastic",
        ELASTIC,
        {"failure": 'law = "sawtooth"\nfracture_energy = 50.0'},
        "failure.law",
    ),
    Unused(
        "bending-of-tension",
        'study = "uniaxial_tension"\n',
        {"bending": "span = 0.05"},
        "bending: unknown key",
    ),
    Unused(
        "mazars-of-lattice",
        SMALL_BENDING,
        {"mazars": "damage_threshold = 1e-4"},
        "mazars: unknown key",
    ),
    Unused(
        "shrinkage-of-surface",
        SMALL_SURFACE,
        {"shrinkage": 'source = "none"'},
        "shrinkage: unknown key",
    ),
    Unused(
        "energy-of-brittle", SMALL_BENDING, {"failure": "fracture_energy = 50.0"}, "failure.law"
    ),
    Unused(
        "strain-of-profile",
        SMALL_BENDING,
        {
            "shrinkage": 'source = "profile"\nsurface_strain = -1e-4\n'
            "penetration_depth = 0.01\nstrain = -1e-4"
        },
        "shrinkage.strain",
    ),
    Unused("drying-without-its-source", SMALL_BENDING, {"drying": "duration = 1000.0"}, "drying"),
]
NEVER_IGNORED = [
    *(pytest.param(u, id=u.id) for u in IGNORED_NOW_REFUSED),
    pytest.param(
        Unused(
            "sawtooth-surface",
            SMALL_SURFACE,
            {"failure": 'law = "sawtooth"\nfracture_energy = 50.0'},
        ),
        marks=[pytest.mark.heavy],
        id="sawtooth-surface",
    ),
    pytest.param(
        Unused("teeth-of-brittle", SMALL_BENDING, {"failure": "teeth = 5"}, "law"),
        id="teeth-of-brittle",
    ),
]


def _results(run: Path) -> dict[str, bytes]:
    """The bytes of the run's tables and of the summary's results but its timings."""
    found = {str(p.relative_to(run)): p.read_bytes() for p in sorted(run.rglob("*.csv"))}
    results = json.loads((run / "summary.json").read_text())["results"]
    timed = [key for key in results if "timing" in key or "wall_time" in key]
    found["results"] = json.dumps({k: v for k, v in results.items() if k not in timed}).encode()
    return found


@pytest.mark.parametrize("unused", NEVER_IGNORED)
def test_a_key_a_study_does_not_use_is_refused_never_ignored(tmp_path, unused):
    from beamparticle.errors import InputError
    from beamparticle.study import load_study, run_study

    text = unused.base
    for section, lines in unused.lines.items():
        text = with_section(text, section, lines)
    path = tmp_path / "with.toml"
    path.write_text(text)
    if unused.refused is not None:
        result = beamparticle_in_process("run", path, "--out", tmp_path / "out")
        assert result.returncode == 2 and unused.refused in result.stderr, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "out").exists()
        return
    keys = [line.split()[0] for lines in unused.lines.values() for line in lines.splitlines()]
    (tmp_path / "without.toml").write_text(unused.base)
    try:
        runs = {
            name: _results(run_study(load_study(file), tmp_path / name, quick=True).directory)
            for name, file in (("with", path), ("without", tmp_path / "without.toml"))
        }
    except InputError as error:  # refused, before or while running: the key is named
        assert any(key in str(error) for key in keys), error
        return
    assert runs["with"] != runs["without"], "the key was ignored: the same results"
