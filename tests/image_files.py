"""Image files for tests of bad input: large images in small files, made in milliseconds.

Each claims its size in its header as a real file of that size would (the PNG and JPEG
headers of a small image with their dimensions rewritten, a TIFF of compressed zero
tiles written as they are): a reader that decodes before checking the size would need
gigabytes.
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np


def _small(fmt: str) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.full((16, 16), 128, np.uint8)).save(buffer, format=fmt)
    return buffer.getvalue()


def large_png(path: Path, rows: int, cols: int) -> Path:
    """A PNG whose header says `rows` x `cols` (its pixel data that of 16 x 16)."""
    data = bytearray(_small("PNG"))
    start = 8 + 8  # signature, then the IHDR chunk's length and type
    data[start : start + 8] = struct.pack(">II", cols, rows)
    crc = zlib.crc32(bytes(data[start - 4 : start + 13]))
    data[start + 13 : start + 17] = struct.pack(">I", crc)
    path.write_bytes(bytes(data))
    return path


def large_jpeg(path: Path, rows: int, cols: int) -> Path:
    """A JPEG whose frame header says `rows` x `cols` (its data that of 16 x 16)."""
    data = bytearray(_small("JPEG"))
    frame = data.index(b"\xff\xc0")  # baseline start of frame: length, precision, size
    data[frame + 5 : frame + 9] = struct.pack(">HH", rows, cols)
    path.write_bytes(bytes(data))
    return path


def large_tiff(path: Path, rows: int, cols: int) -> Path:
    """A tiled TIFF of `rows` x `cols` zeros, each tile compressed once (a small file)."""
    import tifffile

    side = 1024
    tile = zlib.compress(bytes(side * side))
    tiles = -(-rows // side) * -(-cols // side)
    tifffile.imwrite(
        path,
        (tile for _ in range(tiles)),
        shape=(rows, cols),
        dtype="uint8",
        tile=(side, side),
        compression="zlib",
    )
    return path


LARGE = {".png": large_png, ".jpg": large_jpeg, ".tif": large_tiff}
