"""The train-segmenter command, and analyze-image with the segmenter it writes."""

import json

import numpy as np
from PIL import Image

from tests.cli_helpers import beamparticle_in_process


def grid(folder):
    grey = np.full((160, 200), 200, np.uint8)
    grey[:, 19::30] = grey[19::30, :] = 60
    labels = np.where(grey < 100, 0, 255).astype(np.uint8)
    Image.fromarray(grey).save(folder / "grid.png")
    Image.fromarray(labels).save(folder / "labels.png")


def test_a_segmenter_is_trained_scored_and_used(tmp_path):
    grid(tmp_path)
    out = tmp_path / "grid.segmenter"
    trained = beamparticle_in_process(
        "train-segmenter", tmp_path / "grid.png", tmp_path / "labels.png", "--out", out,
        "--pixel-size", "1e-4", "--trees", "5",
    )  # fmt: skip
    assert trained.returncode == 0, trained.stderr
    assert "balanced_accuracy = " in trained.stdout and out.is_file()
    again = beamparticle_in_process(
        "train-segmenter", tmp_path / "grid.png", tmp_path / "labels.png", "--out", out,
        "--pixel-size", "1e-4", "--trees", "5", "--overwrite",
    )  # fmt: skip
    assert again.returncode == 0, again.stderr  # it replaces its own file
    run = tmp_path / "run"
    analysed = beamparticle_in_process(
        "analyze-image", tmp_path / "grid.png", "--pixel-size", "1e-4", "--segmenter", out,
        "--out", run, "--ks-samples", "0",
    )  # fmt: skip
    assert analysed.returncode == 0, analysed.stderr
    summary = json.loads((run / "summary.json").read_text())
    assert summary["options"]["threshold"]["method"] == "segmenter"
    assert summary["results"]["n_regions"] == 24  # the 6 x 4 cells the grid closes
