"""Reading crack images: PNG, JPEG or TIFF files, grey or colour, as grey floats in [0, 1].

The size of an image is read from its header before any pixel is decoded
(:func:`image_header`), and an image larger than ``max_pixels`` (default
:data:`MAX_PIXELS`, about 8000 x 8000) is refused: the analysis holds some 70 bytes a
pixel, so a small compressed file of 20000 x 20000 pixels would need tens of GB. A
TIFF of several pages (a stack), or an animated PNG, is refused unless a page is
chosen; a JPEG is read as its primary image (the one every viewer shows).
"""

from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from beamparticle.errors import InputError

__all__ = [
    "IMAGE_SUFFIXES",
    "MAX_PIXELS",
    "ImageHeader",
    "image_header",
    "read_image",
    "read_pixels",
    "as_grey",
    "crop_image",
    "crop_shape",
]

#: file name suffixes read by :func:`read_image`
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff")
_TIFF = (".tif", ".tiff")

#: the smallest image side that can hold a crack pattern (px)
MIN_SIDE = 8

#: the largest image read unless asked (pixels): 64 million, about 8000 x 8000 (a 61
#: megapixel camera's photograph passes; the analysis then holds about 4.5 GB)
MAX_PIXELS = 64_000_000


@dataclass(frozen=True)
class ImageHeader:
    """What the header of an image file says, before any pixel is decoded.

    Attributes
    ----------
    rows, cols : int
        Size of the chosen page (px).
    samples : int
        Values per pixel: 1 grey, 2 grey + alpha, 3 colour, 4 colour + alpha.
    pages : int
        Pages (images) in the file: several for a TIFF stack or an animated PNG
        (reduced-resolution TIFF pages, thumbnails, are not counted).
    """

    rows: int
    cols: int
    samples: int
    pages: int

    @property
    def pixels(self) -> int:
        return self.rows * self.cols


@contextmanager
def _pillow_limit(max_pixels: int):
    """Pillow's own bound on the pixels it opens, raised to `max_pixels` if below it
    (:func:`read_image` checks its bound first; Pillow would refuse a larger one)."""
    from PIL import Image

    kept = Image.MAX_IMAGE_PIXELS
    if kept is not None and kept < max_pixels:
        Image.MAX_IMAGE_PIXELS = max_pixels
    try:
        yield
    finally:
        Image.MAX_IMAGE_PIXELS = kept


def _undecodable(error: Exception, key: str) -> InputError:
    reason = str(error).splitlines()[0] if str(error) else type(error).__name__
    return InputError(f"cannot decode the image ({reason})", key=key)


def _checked_file(path: Path) -> str:
    """The key naming `path` once it is a non-empty file with an image suffix."""
    key = str(path)
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        if not path.exists():
            raise InputError("no such file or directory", key=key)
        raise InputError(
            f"expected a PNG, JPEG or TIFF image ({', '.join(IMAGE_SUFFIXES)}), "
            f"got the suffix {path.suffix!r}",
            key=key,
        )
    try:
        size = path.stat().st_size
    except OSError as error:
        raise InputError(f"cannot read the image: {error.strerror}", key=key) from None
    if not path.is_file():
        raise InputError("expected an image file, got a directory", key=key)
    if size == 0:
        raise InputError("the image file is empty", key=key)
    return key


def _tiff_pages(tiff) -> list:
    """The full-resolution pages of an open TIFF (thumbnails left out)."""
    return [page for page in tiff.pages if not getattr(page, "is_reduced", False)]


def _chosen(pages: int, page: int | None, key: str) -> int:
    """The index of the page read: `page`, or the only one."""
    if page is None:
        if pages > 1:
            raise InputError(
                f"holds {pages} pages (a multi-page TIFF or an animated PNG): choose the one "
                f"to analyse with --page (0 to {pages - 1})",
                key=key,
            )
        return 0
    if not 0 <= page < pages:
        raise InputError(
            f"--page: expected 0 to {pages - 1} (the file holds {pages} "
            f"page{'s' if pages > 1 else ''}), got {page}",
            key=key,
        )
    return page


def image_header(path: str | Path, *, page: int | None = None) -> ImageHeader:
    """Return the size and pages of the image file `path`, read from its header only.

    `page` chooses the page whose size is returned (default: the only one; a file of
    several pages is refused). Raises :class:`~beamparticle.errors.InputError` naming
    the file if it is missing, empty, not a PNG/JPEG/TIFF or its header unreadable.
    """
    path = Path(path)
    key = _checked_file(path)
    if path.suffix.lower() in _TIFF:
        import tifffile

        try:
            with tifffile.TiffFile(path) as tiff:
                pages = _tiff_pages(tiff)
                if not pages:
                    raise ValueError("no image in the file")
                chosen = pages[_chosen(len(pages), page, key)]
                if chosen.imagedepth > 1:
                    raise InputError(
                        f"expected a 2D image, got a volume of {chosen.imagedepth} slices",
                        key=key,
                    )
                return ImageHeader(
                    int(chosen.imagelength),
                    int(chosen.imagewidth),
                    int(chosen.samplesperpixel),
                    len(pages),
                )
        except InputError:
            raise
        except Exception as error:  # the TIFF reader raises many types; all mean unreadable
            raise _undecodable(error, key) from None
    from PIL import Image

    try:
        with warnings.catch_warnings(), _pillow_limit(2**62), Image.open(path) as image:
            warnings.simplefilter("ignore")
            cols, rows = image.size
            # a JPEG's further frames (MPO: a depth map, a preview) are not pages
            frames = 1 if image.format in ("JPEG", "MPO") else getattr(image, "n_frames", 1)
            header = ImageHeader(int(rows), int(cols), len(image.getbands()), int(frames))
    except Exception as error:  # Pillow raises many types; all mean unreadable
        raise _undecodable(error, key) from None
    _chosen(header.pages, page, key)
    return header


def read_image(
    path: str | Path, *, max_pixels: int = MAX_PIXELS, page: int | None = None
) -> np.ndarray:
    """Return the image in the file `path` as a grey float array in [0, 1].

    The header is checked before any pixel is decoded (:func:`image_header`): an image
    of more than `max_pixels` pixels, or with more than 4 values a pixel, is refused,
    and so is a file of several pages unless `page` (from 0) chooses one. Colour
    images are converted to luminance (:func:`as_grey`). Raises
    :class:`~beamparticle.errors.InputError` naming the file if it is missing, empty,
    not a PNG/JPEG/TIFF, too large, unreadable, or not a single 2D image.
    """
    return as_grey(read_pixels(path, max_pixels=max_pixels, page=page), key=str(path))


def read_pixels(
    path: str | Path, *, max_pixels: int = MAX_PIXELS, page: int | None = None
) -> np.ndarray:
    """Return the pixels of the image file `path` as decoded (its type, its channels).

    Checked as :func:`read_image` checks them; for images whose channels matter (the
    alpha of a label image).
    """
    path = Path(path)
    key = str(path)
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, int) or max_pixels < 1:
        raise InputError(
            f"expected a positive number of pixels, got {max_pixels!r}", key="--max-pixels"
        )
    header = image_header(path, page=page)
    if header.pixels > max_pixels:
        raise InputError(
            f"the image is {header.cols} x {header.rows} pixels ({header.pixels:.3g}), more "
            f"than the limit of {max_pixels:.3g}: crop it, or raise the limit with "
            "--max-pixels",
            key=key,
        )
    if header.samples > 4:
        raise InputError(
            f"expected a grey or colour image (1 to 4 values a pixel), got {header.samples}",
            key=key,
        )
    index = 0 if page is None else page
    try:
        with warnings.catch_warnings(), _pillow_limit(max_pixels):
            # the decoders warn about each plugin tried on a file they cannot decode
            warnings.simplefilter("ignore")
            pixels = _decoded(path, index)
    except Exception as error:  # the decoders raise many types; all mean unreadable
        raise _undecodable(error, key) from None
    return pixels


def _decoded(path: Path, index: int) -> np.ndarray:
    """The pixels of page `index` of the image file `path` (checked by its header)."""
    if path.suffix.lower() in _TIFF:
        import tifffile

        with tifffile.TiffFile(path) as tiff:
            pixels = np.asarray(_tiff_pages(tiff)[index].asarray())
        if pixels.ndim == 3 and pixels.shape[0] in (3, 4) and pixels.shape[-1] not in (3, 4):
            pixels = np.moveaxis(pixels, 0, -1)  # colour planes stored apart
        return pixels
    import imageio.v3 as iio

    return np.asarray(iio.imread(path, index=index))


def as_grey(image: np.ndarray, *, key: str = "image") -> np.ndarray:
    """Return `image` (grey ``(rows, cols)`` or colour ``(rows, cols, 3|4)``) as grey in [0, 1].

    Integer images are scaled by their type's range (uint8 by 255, uint16 by 65535);
    float images already in [0, 1] are kept, others are rescaled by their own range.
    RGBA images are composed over white before conversion. The input is not modified.
    """
    from skimage import color, util

    image = np.asarray(image)
    if image.ndim == 3 and image.shape[-1] in (1, 2):  # grey, or grey + alpha
        image = image[..., 0]
    if image.ndim == 3 and image.shape[-1] not in (3, 4) or image.ndim not in (2, 3):
        raise InputError(
            "expected a single grey (rows, cols) or colour (rows, cols, 3|4) image, "
            f"got an array of shape {image.shape}",
            key=key,
        )
    if image.dtype == bool:
        image = image.astype(np.float64)
    if not (np.issubdtype(image.dtype, np.integer) or np.issubdtype(image.dtype, np.floating)):
        raise InputError(f"expected numeric pixel values, got {image.dtype}", key=key)
    if min(image.shape[:2]) < MIN_SIDE:
        raise InputError(
            f"expected an image of at least {MIN_SIDE} x {MIN_SIDE} pixels, got {image.shape[:2]}",
            key=key,
        )
    if np.issubdtype(image.dtype, np.floating):
        if not np.all(np.isfinite(image)):
            raise InputError("expected finite pixel values, got NaN or inf", key=key)
        low, high = float(image.min()), float(image.max())
        if low < 0 or high > 1:
            span = high - low
            image = (image - low) / span if span > 0 else np.zeros_like(image)
        image = image.astype(np.float64, copy=False)
    else:
        image = util.img_as_float64(image)
    if image.ndim == 3:
        if image.shape[-1] == 4:
            image = color.rgba2rgb(image, background=(1.0, 1.0, 1.0))
        image = color.rgb2gray(image)
    return image


def crop_image(image: np.ndarray, box: tuple[int, int, int, int] | None) -> np.ndarray:
    """Return the part ``(left, top, right, bottom)`` (px, right/bottom excluded) of `image`.

    ``None`` returns the whole image. The crop is a view: the input is not copied.
    """
    if box is None:
        return image
    crop_shape(image.shape[:2], box)
    left, top, right, bottom = (int(v) for v in box)
    return image[top:bottom, left:right]


def crop_shape(shape: tuple[int, int], box: tuple[int, int, int, int] | None) -> tuple[int, int]:
    """Return ``(rows, cols)`` of the crop `box` of an image of `shape` (checked)."""
    rows, cols = shape[:2]
    if box is None:
        return rows, cols
    left, top, right, bottom = (int(v) for v in box)
    if not (0 <= left < right <= cols and 0 <= top < bottom <= rows):
        raise InputError(
            f"expected 0 <= left < right <= {cols} and 0 <= top < bottom <= {rows} (px), "
            f"got {tuple(box)}",
            key="crop",
        )
    if min(right - left, bottom - top) < MIN_SIDE:
        raise InputError(
            f"expected a crop of at least {MIN_SIDE} x {MIN_SIDE} pixels, got {tuple(box)}",
            key="crop",
        )
    return bottom - top, right - left
