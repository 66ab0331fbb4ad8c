"""The default analysis on real photographs of cracked surfaces (tests/data/real/).

Photographs nobody here made, with what is right for each from their authors' labels
or skeletons (tests/data/real/README.md): the defaults, no per-image option. Each test
also checks a mechanism on real pixels: one centreline per wide crack, voids and
inclusions left out, the specimen's face found against its background, and texture
taken for cracks reported as untrustworthy.
"""

from pathlib import Path

import numpy as np
import pytest

from beamparticle.imaging import AnalysisOptions, Ridges, analyze_cracks, read_image
from beamparticle.imaging.face import WholeImage

REAL = Path(__file__).parents[1] / "data" / "real"
PIXEL = 50e-6


def analysis(name, *, pixel=PIXEL, crop=None, grey=None, **options):
    grey = read_image(REAL / name) if grey is None else grey
    return analyze_cracks(
        grey, AnalysisOptions(pixel_size=pixel, crop=crop, ks_samples=0, **options)
    )


#: a part of the 20 Mpx slag photograph (px): two cracks and their junction over the
#: bead-like texture
SLAG_CROP = (0, 0, 2000, 1600)


@pytest.fixture(scope="module")
def slag_photograph():
    return read_image(REAL / "slag_IMG0062.jpg")


@pytest.fixture(scope="module")
def craquelure():
    return analysis("craquelure_ge230.jpg")


@pytest.fixture(scope="module")
def slag_face():
    return analysis("slag_WG2_470_photo.png")


def test_the_craquelure_cells_are_counted(craquelure):
    """140-220 cells (the authors' skeleton gives about 163, a count by eye 180-220)."""
    assert 140 <= craquelure.regions.count <= 220
    assert 2.0e-3 <= craquelure.regions.equivalent_radius.mean() <= 3.0e-3
    assert craquelure.quality.trustworthy, craquelure.warnings


def test_the_craquelure_agrees_with_its_authors_skeleton(craquelure):
    """An independent binarisation (the authors') through the same regions: within 10 %."""
    authors = analysis("craquelure_ge230_authors_skeleton.png")
    assert abs(craquelure.regions.count / authors.regions.count - 1) < 0.10
    mean, mean_authors = (r.regions.equivalent_radius.mean() for r in (craquelure, authors))
    assert abs(mean / mean_authors - 1) < 0.05


def test_open_cracks_on_a_slag_face_close_no_cell(slag_face):
    assert slag_face.regions.count <= 1
    assert slag_face.skeleton.sum() * PIXEL > 0.04  # the cracks are found: 40 mm or more


def test_the_slag_face_is_found_against_its_background(slag_face):
    """The black background below the prism (rows 470 on) is not the face."""
    outside = slag_face.outside
    assert outside[480:].mean() > 0.95 and outside[:440].mean() == 0
    assert 0.80 < slag_face.results()["face_fraction"] < 0.88
    assert not slag_face.skeleton[465:].any()  # the face's edge is no crack
    whole = analysis("slag_WG2_470_photo.png", face=WholeImage())
    assert whole.skeleton[440:].sum() > 300  # without it, the edge is the longest line


def test_voids_and_the_inclusion_leave_no_line(slag_face):
    """A pore of 1.5 mm, one touching the crack, and a light inclusion: no line, no cell."""
    rows, cols = np.mgrid[0:561, 0:561]
    for row, col, radius in ((35, 330, 14), (425, 132, 12), (378, 460, 8)):
        inside = (rows - row) ** 2 + (cols - col) ** 2 <= radius**2
        assert not slag_face.skeleton[inside].any(), (row, col)


def test_a_wide_crack_thins_to_one_centreline():
    """The authors' mask: cracks up to 7 px wide give one line each, no closed cell."""
    mask = analysis("slag_WG2_470_crack_mask.png")
    assert mask.regions.count == 0
    # the vertical crack from (row 280, col 245) to the bottom: one line per row
    band = mask.skeleton[300:440, 230:290]
    runs = np.count_nonzero(np.diff(band.astype(int), axis=1) == 1, axis=1)
    assert np.all(runs == 1), runs


def test_texture_does_not_close_cells_on_a_slag_surface(slag_photograph):
    """The bead-like texture of a 20 Mpx photograph: at most 5 closed cells."""
    surface = analysis("", grey=slag_photograph, pixel=15e-6, crop=SLAG_CROP)
    assert surface.regions.count <= 5
    assert surface.skeleton.sum() * 15e-6 > 0.03  # the cracks are found: 30 mm or more


def test_texture_taken_for_cracks_is_said_untrustworthy(slag_photograph):
    """Without the texture floor and the length filter, texture floods the mask: flagged."""
    surface = analysis(
        "",
        grey=slag_photograph,
        pixel=15e-6,
        crop=SLAG_CROP,
        threshold=Ridges(above_texture=False),
        min_crack_length=0.0,
    )
    assert surface.results()["line_fraction"] > 0.9  # the mask floods...
    assert "flooded" in [issue.code for issue in surface.quality.issues]  # ...and it says so
    assert surface.results()["trustworthy"] is False


@pytest.mark.slow
def test_texture_closes_no_cell_on_the_whole_slag_photograph(slag_photograph):
    surface = analysis("", grey=slag_photograph, pixel=15e-6)
    assert surface.regions.count <= 5


def test_a_segmenter_learns_the_authors_labels_of_the_slag_face():
    """Trained on the authors' mask with a quarter of the blocks held out."""
    from beamparticle.imaging.segmenter import Trained, read_labels, train_segmenter

    grey = read_image(REAL / "slag_WG2_470_photo.png")
    labels = read_labels(REAL / "slag_WG2_470_crack_mask.png", shape=grey.shape)
    segmenter = train_segmenter(
        [grey], [labels], pixel_size=PIXEL, trees=20, rng=np.random.default_rng(0)
    )
    assert segmenter.score.balanced_accuracy > 0.9 and segmenter.score.crack_f1 > 0.75
    result = analyze_cracks(
        grey, AnalysisOptions(pixel_size=PIXEL, threshold=Trained(segmenter), ks_samples=0)
    )
    assert result.regions.count == 0 and result.quality.trustworthy
