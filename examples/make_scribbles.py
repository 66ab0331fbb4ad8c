"""Draw the labels (scribbles) of the slag photograph used to train a crack segmenter.

A person scribbles on a photograph with two brushes: a thin black one along cracks, a
wider white one over the surface away from them. This script does the same from a few
strokes given as polylines (in pixels of a 1368-pixel-wide preview of the photograph,
the resolution at which they were drawn): each black stroke is laid on the darkest
pixel within 3 preview pixels of its path (the line the eye follows), each white
stroke where it was drawn. The strokes cover the left half of the photograph only;
its right half is kept to check the segmenter on pixels it never learnt from.

    python examples/make_scribbles.py   # writes tests/data/real/slag_IMG0062_scribbles.png
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PHOTO = ROOT / "tests" / "data" / "real" / "slag_IMG0062.jpg"
OUT = ROOT / "tests" / "data" / "real" / "slag_IMG0062_scribbles.png"
PREVIEW_WIDTH = 1368

#: strokes along cracks (preview pixels, x then y)
CRACK = [
    [(220, 0), (244, 24), (262, 60), (280, 107), (298, 143), (315, 179), (324, 214),
     (339, 256), (357, 292), (381, 339), (411, 375), (428, 417), (446, 452), (464, 500),
     (482, 547), (494, 595)],
    [(0, 235), (24, 235), (60, 247), (101, 262), (137, 256), (179, 250), (226, 253),
     (262, 256), (315, 249), (324, 247)],
    [(495, 597), (525, 592), (550, 590), (580, 595), (615, 602), (645, 590), (675, 575),
     (700, 560)],
    [(495, 597), (470, 615), (440, 630), (410, 657), (380, 665), (350, 671), (320, 677),
     (300, 700), (270, 705), (240, 715), (215, 735), (190, 755), (150, 775), (115, 787),
     (75, 797), (50, 802), (20, 812), (0, 820)],
    [(520, 600), (510, 630), (500, 670), (492, 710), (480, 740), (475, 770), (470, 805),
     (465, 840), (455, 870), (452, 911)],
    [(570, 595), (585, 630), (600, 655), (615, 690), (625, 720), (627, 750), (640, 770),
     (655, 800), (670, 840), (695, 865)],
]  # fmt: skip
#: strokes over the surface: beads, their rims and pores, away from the cracks
SURFACE = [
    [(30, 60), (190, 60)],
    [(420, 60), (650, 80)],
    [(30, 400), (300, 420)],
    [(600, 250), (680, 420)],
    [(100, 500), (350, 520)],
    [(550, 700), (560, 880)],
    [(200, 850), (400, 860)],
    [(420, 150), (560, 200)],
    [(30, 120), (200, 150)],
    [(30, 300), (250, 320)],
    [(350, 100), (650, 130)],
    [(450, 250), (700, 300)],
    [(470, 420), (690, 460)],
    [(500, 500), (690, 530)],
    [(20, 660), (250, 620)],
    [(100, 880), (420, 890)],
    [(20, 450), (180, 560)],
    [(300, 480), (420, 560)],
]


def _path(points, scale):
    """The pixels of a polyline given in preview pixels, every pixel of the photograph."""
    from skimage.draw import line

    rows, cols = [], []
    for (x0, y0), (x1, y1) in zip(points[:-1], points[1:], strict=True):
        r, c = line(round(y0 * scale), round(x0 * scale), round(y1 * scale), round(x1 * scale))
        rows.append(r)
        cols.append(c)
    return np.concatenate(rows), np.concatenate(cols)


def _snapped(rows, cols, darkness, reach):
    """Every other point of a path moved to the darkest pixel within `reach` of it."""
    moved_r, moved_c = [], []
    for r, c in zip(rows[::2], cols[::2], strict=False):
        r0, c0 = max(r - reach, 0), max(c - reach, 0)
        window = darkness[r0 : r + reach + 1, c0 : c + reach + 1]
        dr, dc = np.unravel_index(np.argmin(window), window.shape)
        moved_r.append(r0 + dr)
        moved_c.append(c0 + dc)
    return np.array(moved_r), np.array(moved_c)


def _brush(mask, rows, cols, radius):
    from scipy import ndimage
    from skimage.draw import line

    strokes = np.zeros(mask.shape, dtype=bool)
    for r0, c0, r1, c1 in zip(rows[:-1], cols[:-1], rows[1:], cols[1:], strict=True):
        strokes[line(r0, c0, r1, c1)] = True
    return mask | ndimage.binary_dilation(strokes, iterations=radius)


def main() -> None:
    from scipy import ndimage
    from skimage import io

    from beamparticle.imaging import read_image

    grey = read_image(PHOTO)
    scale = grey.shape[1] / PREVIEW_WIDTH
    darkness = ndimage.gaussian_filter(grey, 3.0)
    reach = round(3 * scale)
    crack = np.zeros(grey.shape, dtype=bool)
    for stroke in CRACK:
        rows, cols = _snapped(*_path(stroke, scale), darkness, reach)
        crack = _brush(crack, rows, cols, 2)
    surface = np.zeros(grey.shape, dtype=bool)
    for stroke in SURFACE:
        surface = _brush(surface, *_path(stroke, scale), 6)
    labels = np.full(grey.shape, 128, dtype=np.uint8)
    labels[surface & ~crack] = 255
    labels[crack] = 0
    io.imsave(OUT, labels, check_contrast=False)
    print(f"{OUT}: {int(crack.sum())} crack and {int((surface & ~crack).sum())} surface pixels")


if __name__ == "__main__":
    main()
