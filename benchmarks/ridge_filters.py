"""Which ridge filter tells cracks from the surface best, on real photographs with labels.

For the slag face (its authors' crack mask) and the craquelure (its authors' skeleton)
of tests/data/real/: the Sato, Meijering and Frangi filters of scikit-image at the
default crack scales, on the light-flattened image; for each, the area under the ROC
curve of its response on crack pixels against surface pixels (away from the labels by
4-6 px), and the 10th percentile on cracks over the 99.9th on the surface. Not a
timing: run by hand,

    .venv/bin/python benchmarks/ridge_filters.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

REAL = Path(__file__).resolve().parents[1] / "tests" / "data" / "real"
PIXEL = 50e-6
CASES = [
    ("slag face", "slag_WG2_470_photo.png", "slag_WG2_470_crack_mask.png", 0, 4),
    ("craquelure", "craquelure_ge230.jpg", "craquelure_ge230_authors_skeleton.png", 0, 6),
]


def main() -> None:
    from scipy import ndimage
    from skimage.filters import frangi, meijering, sato
    from sklearn.metrics import roc_auc_score

    from beamparticle.imaging import read_image
    from beamparticle.imaging.ridges import Ridges, crack_scales
    from beamparticle.imaging.segmentation import DEFAULT_CRACK_WIDTH

    filters = {"sato": sato, "meijering": meijering, "frangi": frangi}
    scales = crack_scales(DEFAULT_CRACK_WIDTH, PIXEL)
    rng = np.random.default_rng(0)
    print(f"{'photograph':12s} {'filter':10s} {'ROC AUC':>8s} {'p10 crack / p99.9 surface':>26s}")
    for name, photo, labels, grow, margin in CASES:
        grey = read_image(REAL / photo).astype(np.float32)
        crack = read_image(REAL / labels) < 0.5
        crack = ndimage.binary_dilation(crack, iterations=grow) if grow else crack
        surface = ~ndimage.binary_dilation(crack, iterations=margin)
        background = Ridges().background(grey, pixel_size=PIXEL, crack_width=DEFAULT_CRACK_WIDTH)
        flat = grey / background
        for label, ridge in filters.items():
            response = ridge(flat, sigmas=scales, black_ridges=True, mode="mirror")
            on, off = response[crack], response[surface]
            off = rng.choice(off, min(off.size, 200_000), replace=False)
            truth = np.r_[np.ones(on.size), np.zeros(off.size)]
            auc = roc_auc_score(truth, np.r_[on, off])
            ratio = np.percentile(on, 10) / np.percentile(off, 99.9)
            print(f"{name:12s} {label:10s} {auc:8.4f} {ratio:26.2f}")


if __name__ == "__main__":
    main()
