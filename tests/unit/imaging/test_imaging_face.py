"""The specimen's face: found against a dark or light background, given, or the whole image."""

import numpy as np
import pytest

from beamparticle.errors import InputError
from beamparticle.imaging.face import AutoFace, FaceMask, WholeImage, face_margin

WIDTHS = (5e-5, 5e-4)
PIXEL = 50e-6


def face_on(background, *, rows=400, cols=500, face_rows=320, rng=None):
    rng = rng or np.random.default_rng(0)
    grey = np.full((rows, cols), background, dtype=float)
    grey[:face_rows] = 0.5 + 0.05 * rng.standard_normal((face_rows, cols))
    grey[:face_rows, 250:254] = 0.1  # a crack as dark as a black background
    return np.clip(grey, 0, 1)


@pytest.mark.parametrize("background", [0.02, 0.97])
def test_a_dark_or_light_background_is_not_the_face(background):
    grey = face_on(background)
    outside = AutoFace().outside(grey, pixel_size=PIXEL, crack_width=WIDTHS, crop=None)
    assert outside[330:].all() and not outside[:310].any()


def test_cracks_voids_and_light_patches_are_the_face():
    rng = np.random.default_rng(1)
    grey = np.clip(0.5 + 0.05 * rng.standard_normal((400, 500)), 0, 1)
    grey[:, 100:108] = 0.05  # a wide crack across the image
    grey[0:30, 300:330] = 0.05  # a void of 1.5 mm at the border
    grey[200:260, 380:440] = 0.75  # a light aggregate
    outside = AutoFace().outside(grey, pixel_size=PIXEL, crack_width=WIDTHS, crop=None)
    assert not outside.any()


def test_a_mask_is_cropped_with_the_image_and_checked():
    mask = np.ones((40, 60), dtype=bool)
    mask[30:] = False
    face = FaceMask(mask)
    outside = face.outside(
        np.zeros((20, 30)), pixel_size=PIXEL, crack_width=WIDTHS, crop=(10, 20, 40, 40)
    )
    assert outside[10:].all() and not outside[:10].any()
    with pytest.raises(InputError, match="face: expected a face mask of the image's size"):
        face.outside(np.zeros((20, 30)), pixel_size=PIXEL, crack_width=WIDTHS, crop=None)
    with pytest.raises(InputError, match="face: expected a face mask of the image's size"):
        face.check((20, 30), crop=None)
    face.check((40, 60), crop=(10, 20, 40, 40))
    with pytest.raises(InputError, match="face: expected a mask with some face"):
        FaceMask(np.zeros((5, 5), dtype=bool))
    assert (
        not WholeImage()
        .outside(np.zeros((9, 9)), pixel_size=PIXEL, crack_width=WIDTHS, crop=None)
        .any()
    )


def test_the_margin_is_where_a_filter_sees_the_edge():
    outside = np.zeros((50, 50), dtype=bool)
    outside[40:] = True
    margin = face_margin(outside, reach=5)
    assert margin[35:].all() and not margin[:35].any()
    assert not face_margin(np.zeros((5, 5), dtype=bool), reach=3).any()
