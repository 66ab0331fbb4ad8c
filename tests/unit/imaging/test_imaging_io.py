"""Reading images: formats, grey and colour, bit depths, crops, and bad files."""

import numpy as np
import pytest
import tifffile
from PIL import Image

from beamparticle.errors import InputError
from beamparticle.imaging.io import as_grey, crop_image, read_image
from tests.image_files import LARGE


@pytest.fixture
def grey8(rng):
    return rng.integers(0, 256, size=(24, 32), dtype=np.uint8)


def test_grey_png_is_scaled_to_unit_range(tmp_path, grey8):
    Image.fromarray(grey8).save(tmp_path / "g.png")
    image = read_image(tmp_path / "g.png")
    assert image.dtype == np.float64 and image.shape == (24, 32)
    np.testing.assert_allclose(image, grey8 / 255)


def test_16_bit_png(tmp_path, grey8):
    deep = grey8.astype(np.uint16) * 257
    Image.fromarray(deep).save(tmp_path / "g16.png")
    np.testing.assert_allclose(read_image(tmp_path / "g16.png"), deep / 65535)


def test_colour_png_is_luminance(tmp_path):
    red = np.zeros((16, 16, 3), dtype=np.uint8)
    red[..., 0] = 255
    Image.fromarray(red).save(tmp_path / "red.png")
    # ITU-R BT.709 luminance, as skimage.color.rgb2gray
    np.testing.assert_allclose(read_image(tmp_path / "red.png"), 0.2125, atol=1e-12)


def test_rgba_is_composed_over_white(tmp_path):
    pixels = np.zeros((16, 16, 4), dtype=np.uint8)  # transparent black
    Image.fromarray(pixels, mode="RGBA").save(tmp_path / "clear.png")
    np.testing.assert_allclose(read_image(tmp_path / "clear.png"), 1.0)


def test_palette_png(tmp_path, grey8):
    Image.fromarray(grey8).convert("P").save(tmp_path / "p.png")
    image = read_image(tmp_path / "p.png")
    assert image.shape == (24, 32)
    np.testing.assert_allclose(image, grey8 / 255, atol=2 / 255)


def test_jpeg_is_read_close_to_the_original(tmp_path):
    smooth = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (48, 1))
    Image.fromarray(smooth).save(tmp_path / "g.jpg", quality=95)
    np.testing.assert_allclose(read_image(tmp_path / "g.jpg"), smooth / 255, atol=0.03)


def test_tiff_float_and_colour(tmp_path, grey8):
    tifffile.imwrite(tmp_path / "f.tif", (grey8 / 255).astype(np.float32))
    np.testing.assert_allclose(read_image(tmp_path / "f.tif"), grey8 / 255, atol=1e-6)
    tifffile.imwrite(tmp_path / "c.tiff", np.stack([grey8] * 3, axis=-1))
    np.testing.assert_allclose(read_image(tmp_path / "c.tiff"), grey8 / 255, atol=1e-6)


def test_float_outside_unit_range_is_rescaled():
    grey = np.array([[-2.0, 0.0], [2.0, 6.0]]).repeat(8, axis=0).repeat(8, axis=1)
    image = as_grey(grey)
    assert image.min() == 0.0 and image.max() == 1.0
    assert grey.max() == 6.0  # input not modified


def test_as_grey_does_not_modify_its_input(rng):
    colour = rng.random((10, 12, 3))
    copy = colour.copy()
    as_grey(colour)
    np.testing.assert_array_equal(colour, copy)


@pytest.mark.parametrize(
    ("array", "needle"),
    [
        (np.zeros((5, 40)), "at least 8 x 8"),
        (np.zeros((4, 10, 10)), "single grey"),
        (np.zeros((10, 10, 5)), "single grey"),
        (np.zeros(100), "single grey"),
        (np.full((10, 10), np.nan), "finite"),
        (np.full((10, 10), "a"), "numeric"),
    ],
)
def test_as_grey_rejects(array, needle):
    with pytest.raises(InputError, match=needle):
        as_grey(array)


def test_multi_page_tiff_is_refused_unless_a_page_is_chosen(tmp_path):
    stack = np.zeros((3, 20, 30), dtype=np.uint8)
    stack[1] = 255  # a blank first page, the image on the second
    tifffile.imwrite(tmp_path / "stack.tif", stack, photometric="minisblack")
    with pytest.raises(InputError, match=r"stack.tif: holds 3 pages .*--page \(0 to 2\)"):
        read_image(tmp_path / "stack.tif")
    np.testing.assert_array_equal(read_image(tmp_path / "stack.tif", page=1), 1.0)
    with pytest.raises(InputError, match=r"--page: expected 0 to 2 .* got 3"):
        read_image(tmp_path / "stack.tif", page=3)
    # pages of different sizes: each is checked against its own header
    with tifffile.TiffWriter(tmp_path / "mixed.tif") as writer:
        writer.write(np.zeros((10, 10), dtype=np.uint8))
        writer.write(np.full((40, 50), 7, dtype=np.uint8))
    assert read_image(tmp_path / "mixed.tif", page=1).shape == (40, 50)
    with pytest.raises(InputError, match="holds 2 pages"):
        read_image(tmp_path / "mixed.tif")


def test_a_thumbnail_page_is_not_a_page(tmp_path, grey8):
    with tifffile.TiffWriter(tmp_path / "thumb.tif") as writer:
        writer.write(grey8)
        writer.write(grey8[::4, ::4], subfiletype=1)  # reduced resolution
    np.testing.assert_allclose(read_image(tmp_path / "thumb.tif"), grey8 / 255)


def test_an_animated_png_needs_a_page(tmp_path, grey8):
    frames = [Image.fromarray(grey8), Image.fromarray(255 - grey8)]
    frames[0].save(tmp_path / "a.png", save_all=True, append_images=frames[1:])
    with pytest.raises(InputError, match="a.png: holds 2 pages"):
        read_image(tmp_path / "a.png")
    np.testing.assert_allclose(read_image(tmp_path / "a.png", page=1), (255 - grey8) / 255)


def test_planar_colour_tiff(tmp_path, grey8):
    planes = np.stack([grey8, grey8, grey8])
    tifffile.imwrite(tmp_path / "p.tif", planes, planarconfig="separate", photometric="rgb")
    np.testing.assert_allclose(read_image(tmp_path / "p.tif"), grey8 / 255, atol=1e-6)


@pytest.mark.parametrize("suffix", [".tif", ".png", ".jpg"])
def test_a_large_image_is_refused_from_its_header(tmp_path, suffix, monkeypatch):
    """20000 x 20000 px (400 million) in a small file: refused before any pixel is
    decoded, whatever the format; the limit can be raised."""
    from beamparticle.imaging import io as image_io

    path = LARGE[suffix](tmp_path / f"huge{suffix}", 20000, 20000)
    assert path.stat().st_size < 2e6

    def no_decoding(*args):
        raise AssertionError("decoded")

    monkeypatch.setattr(image_io, "_decoded", no_decoding)
    with pytest.raises(InputError, match=r"huge.*: the image is 20000 x 20000 pixels .*max-pix"):
        read_image(path)
    small = tmp_path / f"small{suffix}"
    Image.fromarray(np.zeros((100, 120), np.uint8)).save(small)
    with pytest.raises(InputError, match="120 x 100 pixels .* limit of 1e"):
        read_image(small, max_pixels=10_000)
    monkeypatch.undo()
    assert read_image(small, max_pixels=12_000).shape == (100, 120)


def test_a_raised_limit_lets_pillow_open_what_its_own_limit_refuses(tmp_path):
    """Pillow refuses above 179 million pixels itself: a raised --max-pixels reaches the
    decoder (here the header of a 20000 x 20000 PNG over 16 x 16 pixels of data: the
    decoder, not the limit, refuses it)."""
    path = LARGE[".png"](tmp_path / "huge.png", 20000, 20000)
    with pytest.raises(InputError, match="huge.png: cannot decode the image") as error:
        read_image(path, max_pixels=400_000_000)
    assert "decompression bomb" not in str(error.value)


def test_more_than_four_values_a_pixel_is_refused_before_decoding(tmp_path):
    tifffile.imwrite(
        tmp_path / "bands.tif",
        np.zeros((20, 20, 6), np.uint8),
        planarconfig="contig",
        photometric="minisblack",
    )
    with pytest.raises(InputError, match="bands.tif: expected a grey or colour image"):
        read_image(tmp_path / "bands.tif")


def test_bad_files_name_the_file(tmp_path):
    with pytest.raises(InputError, match="missing.png: cannot read the image"):
        read_image(tmp_path / "missing.png")
    (tmp_path / "empty.tif").write_bytes(b"")
    with pytest.raises(InputError, match="empty.tif: the image file is empty"):
        read_image(tmp_path / "empty.tif")
    (tmp_path / "text.jpeg").write_text("not an image")
    with pytest.raises(InputError, match="text.jpeg: cannot decode the image"):
        read_image(tmp_path / "text.jpeg")
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(InputError, match="folder.png: expected an image file"):
        read_image(tmp_path / "folder.png")
    with pytest.raises(InputError, match="cracks.gif: no such file or directory"):
        read_image(tmp_path / "cracks.gif")
    (tmp_path / "cracks.gif").write_bytes(b"GIF89a")
    with pytest.raises(InputError, match="expected a PNG, JPEG or TIFF"):
        read_image(tmp_path / "cracks.gif")
    with pytest.raises(InputError, match="missing_run: no such file or directory"):
        read_image(tmp_path / "missing_run")


def test_crop_is_left_top_right_bottom(rng):
    image = rng.random((30, 40))
    np.testing.assert_array_equal(crop_image(image, (5, 2, 25, 20)), image[2:20, 5:25])
    assert crop_image(image, None) is image


@pytest.mark.parametrize("box", [(0, 0, 41, 30), (10, 0, 10, 30), (-1, 0, 20, 20), (0, 0, 5, 30)])
def test_bad_crop(rng, box):
    with pytest.raises(InputError, match="crop: expected"):
        crop_image(rng.random((30, 40)), box)
