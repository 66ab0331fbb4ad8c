"""A trainable crack segmenter for surfaces no fixed filter handles.

As researchers do with ilastik or Trainable Weka Segmentation: a random forest
(``sklearn.ensemble.RandomForestClassifier``) learns crack from not-crack pixels on one
or a few labelled photographs of a surface, from multiscale features of each pixel
(scikit-image's ``feature.multiscale_basic_features``: gradient magnitude and Hessian
eigenvalues at scales from a crack's width to a millimetre, on the image with its light
divided out), with the ridge filter's own measures (line strength over the crack
widths, over the noise and texture floor, and the grey level over the surface's
median). The smoothed intensity is left out: a pore is as dark as a crack, and a forest
that learnt darkness from scribbles on thin cracks called a wider crack a pore (on the
20 Mpx slag photograph, its widest crack was missed with it, found without it). It is saved to a
file and applied to a series of photographs of the same surface, as the
:class:`Trained` binarisation strategy; the rest of the pipeline (cleaning, skeleton,
regions) is the same.

Scales are in metres, so a segmenter trained at one pixel size applies at another.
Its held-out score (:class:`HeldOutScore`) is measured on blocks of the labelled
images it did not learn from.

Labels are images of the photograph's size: black (grey level at most 0.25) is crack,
white (at least 0.75) is not crack, anything else (mid grey, or transparent) is not
labelled. A full mask (cracks black on white) labels every pixel; scribbles (a few
strokes of black on cracks and white on the surface, over a grey or transparent
canvas) label some.

A segmenter file is a pickle (``joblib``): load only files you made or trust.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging.ridges import (
    LINE_RESPONSE,
    NOISE_RESPONSE,
    TEXTURE_RATIO,
    Ridges,
    crack_scales,
    noise_level,
    ridge_strength,
    texture_level,
)
from beamparticle.imaging.segmentation import DEFAULT_CRACK_WIDTH, Segmentation
from beamparticle.imaging.units import Size, in_pixels

__all__ = [
    "FORMAT",
    "HeldOutScore",
    "Labels",
    "PixelFeatures",
    "Segmenter",
    "Trained",
    "read_labels",
    "train_segmenter",
]

#: version of the segmenter files this code writes and reads
FORMAT = 1
#: what a segmenter file starts with (after joblib's own header): checked on loading
_KIND = "beamparticle crack segmenter"
#: labelled pixels of each class a forest learns from at most (a random sample)
MAX_PER_CLASS = 30_000
#: side of the tiles the features are computed on (px): bounds the memory
TILE = 1024


@dataclass(frozen=True)
class PixelFeatures:
    """The features of each pixel, sizes in m.

    Attributes
    ----------
    crack_width : tuple of float
        narrowest and widest crack (m): the ridge filter's scales and the background's
        closing.
    sigma_min, sigma_max : float
        smallest and largest scale of the multiscale features (m); the smallest is at
        least half a pixel.
    num_sigma : int
        scales between them (geometric).
    """

    crack_width: tuple[float, float] = DEFAULT_CRACK_WIDTH
    sigma_min: float = 2.5e-5
    sigma_max: float = 1e-3
    num_sigma: int = 6

    def scales_px(self, pixel_size: float) -> tuple[float, float]:
        low = max(0.5, self.sigma_min / pixel_size)
        return low, max(low, self.sigma_max / pixel_size)

    def margin_px(self, pixel_size: float) -> int:
        """How far (px) a pixel's multiscale features look: their Gaussians' reach."""
        return math.ceil(4 * self.scales_px(pixel_size)[1]) + 3

    def context(self, grey: np.ndarray, *, pixel_size: float) -> FeatureContext:
        """Return what the features need of the whole image: the flattened grey levels and
        the ridge filter's measures (their background, noise and texture are measured on
        the whole image, so that tiles see the same)."""
        grey = np.asarray(grey, dtype=np.float32)
        ridges = Ridges()
        background = ridges.background(grey, pixel_size=pixel_size, crack_width=self.crack_width)
        flat = grey / background
        scales = crack_scales(self.crack_width, pixel_size)
        strength = ridge_strength(flat, scales)
        window = round(in_pixels(ridges.texture_window, pixel_size, key="texture_window"))
        floor = np.maximum(
            NOISE_RESPONSE / min(scales) * noise_level(grey) / background,
            TEXTURE_RATIO * texture_level(strength, window=window),
        )
        own = np.stack(
            [
                strength / LINE_RESPONSE,
                strength / np.maximum(floor, 1e-6),
                flat / texture_level(flat, window=window),
            ],
            axis=-1,
        )
        return FeatureContext(flat=flat, own=own)

    def tile(
        self, context: FeatureContext, rows: slice, cols: slice, *, pixel_size: float
    ) -> np.ndarray:
        """Return the ``(rows, cols, n)`` float32 features of one tile of the image."""
        from skimage.feature import multiscale_basic_features

        margin = self.margin_px(pixel_size)
        height, width = context.flat.shape
        r0, c0 = max(rows.start - margin, 0), max(cols.start - margin, 0)
        r1, c1 = min(rows.stop + margin, height), min(cols.stop + margin, width)
        low, high = self.scales_px(pixel_size)
        # no smoothed intensity: a pore is as dark as a crack, and a forest that learns
        # darkness from scribbles calls a crack wider than those scribbled a pore
        basic = multiscale_basic_features(
            context.flat[r0:r1, c0:c1],
            intensity=False,
            sigma_min=low,
            sigma_max=high,
            num_sigma=self.num_sigma,
        )
        inner = basic[rows.start - r0 : rows.stop - r0, cols.start - c0 : cols.stop - c0]
        return np.concatenate([inner.astype(np.float32), context.own[rows, cols]], axis=-1)

    def compute(
        self, grey: np.ndarray, *, pixel_size: float, where: np.ndarray | None = None
    ) -> np.ndarray:
        """Return the float32 features of the grey image `grey`: ``(rows, cols, n)``, or
        ``(m, n)`` for the `m` pixels of the mask `where` (row-major), tile by tile so
        that only those are held."""
        context = self.context(grey, pixel_size=pixel_size)
        rows, cols = grey.shape
        tiles = []
        for top in range(0, rows, TILE):
            row = []
            for left in range(0, cols, TILE):
                box = (slice(top, min(top + TILE, rows)), slice(left, min(left + TILE, cols)))
                values = self.tile(context, *box, pixel_size=pixel_size)
                row.append(values if where is None else values[where[box]])
            tiles.append(row)
        if where is None:
            return np.concatenate([np.concatenate(row, axis=1) for row in tiles], axis=0)
        # the pixels of `where` tile by tile: put back in row-major order
        order = np.arange(grey.size).reshape(grey.shape)
        index = np.concatenate(
            [
                order[slice(top, top + TILE), slice(left, left + TILE)][
                    where[slice(top, top + TILE), slice(left, left + TILE)]
                ]
                for top in range(0, rows, TILE)
                for left in range(0, cols, TILE)
            ]
        )
        values = np.concatenate([part for row in tiles for part in row])
        return values[np.argsort(index, kind="stable")]


@dataclass(frozen=True)
class FeatureContext:
    """What the pixel features need of the whole image (see :meth:`PixelFeatures.context`)."""

    flat: np.ndarray
    own: np.ndarray


@dataclass(frozen=True)
class Labels:
    """Which pixels of a photograph are labelled crack, and which not crack."""

    crack: np.ndarray
    surface: np.ndarray

    @property
    def labelled(self) -> np.ndarray:
        return self.crack | self.surface


def read_labels(path: str | Path, *, shape: tuple[int, int]) -> Labels:
    """Return the labels drawn in the image file `path` for a photograph of `shape`.

    Black (grey level at most 0.25) is crack, white (at least 0.75) not crack, other
    grey levels and transparent pixels (alpha under 0.5) are not labelled. Raises
    :class:`InputError` naming the file if it is unreadable, of another size, or
    labels no pixel of either class.
    """
    from skimage import color

    from beamparticle.imaging.io import as_grey, read_pixels

    key = str(path)
    pixels = read_pixels(path)
    alpha = None
    if pixels.ndim == 3 and pixels.shape[-1] in (2, 4):
        scale = np.iinfo(pixels.dtype).max if np.issubdtype(pixels.dtype, np.integer) else 1.0
        alpha = pixels[..., -1] / scale
        opaque = pixels[..., :-1]
        pixels = opaque[..., 0] if opaque.shape[-1] == 1 else opaque
    grey = as_grey(pixels, key=key) if pixels.ndim == 2 else color.rgb2gray(as_float(pixels))
    if grey.shape != tuple(shape):
        raise InputError(
            f"expected labels of the photograph's size ({shape[1]} x {shape[0]} px), got "
            f"{grey.shape[1]} x {grey.shape[0]} px",
            key=key,
        )
    shown = np.ones(grey.shape, dtype=bool) if alpha is None else alpha >= 0.5
    labels = Labels(crack=shown & (grey <= 0.25), surface=shown & (grey >= 0.75))
    if not labels.crack.any() or not labels.surface.any():
        raise InputError(
            "expected pixels of both classes (black: crack, white: not crack), got "
            f"{int(labels.crack.sum())} crack and {int(labels.surface.sum())} not-crack pixels",
            key=key,
        )
    return labels


def as_float(pixels: np.ndarray) -> np.ndarray:
    """Return integer pixel values scaled by their type's range (floats as they are)."""
    from skimage import util

    return util.img_as_float64(pixels) if np.issubdtype(pixels.dtype, np.integer) else pixels


@dataclass(frozen=True)
class HeldOutScore:
    """How the segmenter does on labelled pixels it did not learn from.

    Attributes
    ----------
    accuracy : float
        labelled pixels classified right.
    balanced_accuracy : float
        mean of the crack and not-crack recalls (cracks are a few per cent of a
        photograph: plain accuracy rewards calling nothing crack).
    crack_precision, crack_recall, crack_f1 : float
        of the crack class.
    pixels : int
        labelled pixels held out.
    """

    accuracy: float
    balanced_accuracy: float
    crack_precision: float
    crack_recall: float
    crack_f1: float
    pixels: int

    def describe(self) -> dict:
        return {
            "accuracy": self.accuracy,
            "balanced_accuracy": self.balanced_accuracy,
            "crack_precision": self.crack_precision,
            "crack_recall": self.crack_recall,
            "crack_f1": self.crack_f1,
            "pixels": self.pixels,
        }


def _score(truth: np.ndarray, predicted: np.ndarray) -> HeldOutScore:
    hits = np.count_nonzero(truth & predicted)
    crack, surface = np.count_nonzero(truth), np.count_nonzero(~truth)
    called = np.count_nonzero(predicted)
    rejected = np.count_nonzero(~truth & ~predicted)
    precision = hits / called if called else 0.0
    recall = hits / crack if crack else 0.0
    return HeldOutScore(
        accuracy=(hits + rejected) / truth.size,
        balanced_accuracy=(recall + (rejected / surface if surface else 0.0)) / 2,
        crack_precision=precision,
        crack_recall=recall,
        crack_f1=2 * precision * recall / (precision + recall) if hits else 0.0,
        pixels=int(truth.size),
    )


@dataclass(frozen=True, eq=False)
class Segmenter:
    """A random forest that tells crack pixels from the others, and how it was made.

    Attributes
    ----------
    forest : sklearn.ensemble.RandomForestClassifier
        classes 0 (not crack) and 1 (crack).
    features : PixelFeatures
        the pixel features it reads.
    pixel_size : float
        pixel size of the images it learnt from (m).
    score : HeldOutScore or None
        on the held-out blocks (None if nothing was held out).
    trained_on : tuple of str
        the images and labels it learnt from.
    """

    forest: object
    features: PixelFeatures
    pixel_size: float
    score: HeldOutScore | None
    trained_on: tuple[str, ...] = ()

    def probability(self, grey: np.ndarray, *, pixel_size: float) -> np.ndarray:
        """Return the probability that each pixel of `grey` is crack, tile by tile.

        The tiles' features are those of the whole image (the context is computed once,
        the multiscale features with a margin of their reach): tiles bound the memory
        (some 30 features a pixel), not the result.
        """
        rows, cols = grey.shape
        context = self.features.context(grey, pixel_size=pixel_size)
        out = np.empty((rows, cols), dtype=np.float32)
        for top in range(0, rows, TILE):
            for left in range(0, cols, TILE):
                box = (slice(top, min(top + TILE, rows)), slice(left, min(left + TILE, cols)))
                values = self.features.tile(context, *box, pixel_size=pixel_size)
                flat = values.reshape(-1, values.shape[-1])
                out[box] = self.forest.predict_proba(flat)[:, 1].reshape(values.shape[:2])
        return out

    def describe(self) -> dict:
        return {
            "pixel_size_m": self.pixel_size,
            "trained_on": list(self.trained_on),
            "held_out": self.score.describe() if self.score else None,
            "trees": int(self.forest.n_estimators),
            "features": {
                "crack_width_m": list(self.features.crack_width),
                "sigma_min_m": self.features.sigma_min,
                "sigma_max_m": self.features.sigma_max,
                "num_sigma": self.features.num_sigma,
            },
        }

    def save(self, path: str | Path) -> Path:
        """Write the segmenter to `path` (written apart, then moved: never half a file)."""
        import os

        import joblib
        import sklearn

        path = Path(path)
        partial = path.with_name(path.name + ".partial")
        payload = {
            "kind": _KIND,
            "format": FORMAT,
            "sklearn": sklearn.__version__,
            "segmenter": self,
        }
        joblib.dump(payload, partial, compress=3)
        os.replace(partial, path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Segmenter:
        """Return the segmenter saved in `path`; :class:`InputError` naming it otherwise."""
        import joblib
        import sklearn

        path = Path(path)
        key = str(path)
        if not path.is_file():
            raise InputError(
                "expected a segmenter file (train-segmenter --out), got none", key=key
            )
        try:
            payload = joblib.load(path)
        except Exception as error:  # a file that is not joblib's raises many types
            raise InputError(
                "expected a segmenter file (train-segmenter --out), cannot read it as one "
                f"({type(error).__name__})",
                key=key,
            ) from None
        if not isinstance(payload, dict) or payload.get("kind") != _KIND:
            raise InputError("expected a segmenter file (train-segmenter --out)", key=key)
        if payload.get("format") != FORMAT:
            raise InputError(
                f"expected a segmenter of format {FORMAT}, got {payload.get('format')!r}: "
                "train it again with this version",
                key=key,
            )
        if payload.get("sklearn") != sklearn.__version__:
            import warnings

            warnings.warn(
                f"{key}: trained with scikit-learn {payload.get('sklearn')}, loaded with "
                f"{sklearn.__version__}",
                stacklevel=2,
            )
        return payload["segmenter"]


def is_segmenter_file(path: str | Path) -> bool:
    """Whether `path` holds a segmenter this package wrote (read without error)."""
    try:
        Segmenter.load(path)
    except (InputError, OSError):
        return False
    return True


def _held_out_blocks(shape: tuple[int, int], share: float, rng) -> np.ndarray:
    """Return a mask of square blocks (an eighth of the smaller side) chosen at random."""
    side = max(16, min(shape) // 8)
    rows, cols = -(-shape[0] // side), -(-shape[1] // side)
    chosen = rng.random((rows, cols)) < share
    mask = np.repeat(np.repeat(chosen, side, axis=0), side, axis=1)
    return mask[: shape[0], : shape[1]]


def train_segmenter(
    images: list[np.ndarray],
    labels: list[Labels],
    *,
    pixel_size: float,
    features: PixelFeatures | None = None,
    held_out: float = 0.25,
    trees: int = 50,
    rng: np.random.Generator,
    names: tuple[str, ...] = (),
) -> Segmenter:
    """Return a segmenter learnt from grey `images` and their `labels`.

    A share `held_out` of square blocks of each image is held out: the forest learns
    from the labelled pixels of the others, is scored on the held-out ones, then learns
    again from all of them (the segmenter saved). Each class is sampled to at most
    :data:`MAX_PER_CLASS` pixels.
    """
    from sklearn.ensemble import RandomForestClassifier

    if not 0 <= held_out < 1:
        raise InputError(f"expected 0 <= held-out share < 1, got {held_out}", key="held_out")
    if int(trees) != trees or trees < 1:
        raise InputError(f"expected a positive number of trees, got {trees}", key="trees")
    features = features or PixelFeatures()
    learnt, kept = [], []
    for grey, label in zip(images, labels, strict=True):
        values = features.compute(grey, pixel_size=pixel_size)
        mask = (
            _held_out_blocks(grey.shape, held_out, rng) if held_out else np.zeros(grey.shape, bool)
        )
        learnt.append((values[label.labelled & ~mask], label.crack[label.labelled & ~mask]))
        kept.append((values[label.labelled & mask], label.crack[label.labelled & mask]))

    def forest_of(parts):
        x = np.concatenate([p[0] for p in parts])
        y = np.concatenate([p[1] for p in parts])
        chosen = []
        for cls in (False, True):
            where = np.flatnonzero(y == cls)
            if where.size == 0:
                raise InputError(
                    "expected labelled pixels of both classes outside the held-out blocks",
                    key="labels",
                )
            chosen.append(rng.choice(where, min(where.size, MAX_PER_CLASS), replace=False))
        chosen = np.concatenate(chosen)
        forest = RandomForestClassifier(
            n_estimators=int(trees),
            min_samples_leaf=5,
            n_jobs=1,
            random_state=int(rng.integers(2**31)),
        )
        return forest.fit(x[chosen], y[chosen].astype(np.int8))

    score = None
    if held_out and sum(p[1].size for p in kept):
        forest = forest_of(learnt)
        x = np.concatenate([p[0] for p in kept])
        truth = np.concatenate([p[1] for p in kept])
        score = _score(truth, forest.predict_proba(x)[:, 1] >= 0.5)
    everything = [
        (np.concatenate([a[0], b[0]]), np.concatenate([a[1], b[1]]))
        for a, b in zip(learnt, kept, strict=True)
    ]
    return Segmenter(
        forest=forest_of(everything),
        features=features,
        pixel_size=pixel_size,
        score=score,
        trained_on=tuple(names),
    )


@dataclass(frozen=True, eq=False)
class Trained:
    """Crack pixels as a trained :class:`Segmenter` sees them (probability at least 1/2).

    The line mask and the crack pixels are the pixels the segmenter calls crack; the
    dark pixels are the ridge filter's (darker than the surface's median by a crack's
    contrast).
    """

    #: no isotropic closing: gaps are bridged along the cracks
    closing_radius: ClassVar[Size] = 0.0

    segmenter: Segmenter
    source: str = "segmenter"
    threshold: float = field(default=0.5)

    def segment(
        self, surface: np.ndarray, *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> Segmentation:
        crack = self.segmenter.probability(surface, pixel_size=pixel_size) >= self.threshold
        dark = Ridges().dark_pixels(surface, pixel_size=pixel_size, crack_width=crack_width)
        return Segmentation(lines=crack, cracks=crack, dark=dark)

    def check(
        self, shape: tuple[int, int], *, pixel_size: float, crack_width: tuple[Size, Size]
    ) -> None:
        """Any image suits a segmenter (its features are at scales in m)."""

    def describe(self, *, pixel_size: float, crack_width: tuple[Size, Size]) -> dict:
        return {"method": "segmenter", "file": self.source, **self.segmenter.describe()}
