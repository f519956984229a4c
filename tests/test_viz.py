"""texsketch.viz: pictures checked against values worked out by hand or by PIL/colorsys."""

import colorsys
import io

import numpy as np
import pytest
from PIL import Image

from texsketch import InputError
from texsketch.segmentation import Regions
from texsketch.viz import (
    contact_sheet,
    direction_image,
    field_image,
    png_bytes,
    region_overlay,
    to_rgb8,
)


def two_regions():
    lab = np.zeros((6, 10), np.int32)
    lab[1:5, 1:4] = 1
    lab[1:5, 6:9] = 2
    return Regions.from_labels(lab)


def test_to_rgb8_rounds_gray_floats_and_drops_alpha():
    g = np.array([[0.0, 0.5, 1.0]], np.float32)
    assert to_rgb8(g).tolist() == [[[0, 0, 0], [128, 128, 128], [255, 255, 255]]]
    rgba = np.zeros((1, 1, 4), np.uint8) + np.array([1, 2, 3, 4], np.uint8)
    assert to_rgb8(rgba).tolist() == [[[1, 2, 3]]]


def test_png_bytes_decode_to_the_same_pixels_with_pil():
    img = (np.arange(4 * 5 * 3).reshape(4, 5, 3) * 3).astype(np.uint8)
    with Image.open(io.BytesIO(png_bytes(img))) as im:
        assert im.mode == "RGB" and np.array_equal(np.asarray(im), img)


def test_contact_sheet_size_and_fitted_tiles():
    # 2 rows × 3 columns of 16-px tiles with 2-px gaps and no header:
    # H = 2·(16 + 2) + 2, W = 3·(16 + 2) + 2
    rows = [[np.zeros((8, 8))] * 3, [np.zeros((4, 8, 3), np.uint8)]]
    sheet = contact_sheet(rows, tile=16, gap=2)
    assert sheet.shape == (38, 56, 3)
    assert (sheet[2:18, 2:18] == 0).all()  # an 8×8 black image fills its tile
    # a 4×8 image is fitted to 8×16, centred vertically in the second row's first tile
    assert (sheet[20 + 4 : 20 + 12, 2:18] == 0).all()
    assert (sheet[20:24, 2:18] == 255).all() and (sheet[20:38, 20:] == 255).all()


def test_region_overlay_tints_regions_darkens_outlines_keeps_paper():
    regions = two_regions()
    ov = region_overlay(regions)
    assert ov.shape == (6, 10, 3) and ov.dtype == np.uint8
    assert (ov[0, 0] == 255).all() and (ov[:, 5] == 255).all()  # no region: paper
    # region 1 (first in order, k = 0) takes hue 0, S 0.75, L 0.65 at alpha 0.55
    r, g, b = colorsys.hls_to_rgb(0.0, 0.65, 0.75)
    expect = np.rint((0.45 + 0.55 * np.array([r, g, b])) * 255)
    assert np.abs(ov[2, 2].astype(int) - expect).max() <= 1  # interior pixel
    assert np.abs(ov[1, 1].astype(int) - np.rint(expect * 0.6)).max() <= 1  # outline
    assert not np.array_equal(ov[2, 2], ov[2, 7])  # neighbouring regions differ
    assert np.array_equal(ov, region_overlay(regions))  # same partition, same picture


def test_region_overlay_multiplies_the_sketch_and_checks_its_shape():
    regions = two_regions()
    sketch = np.ones((6, 10), np.float32)
    sketch[0, :] = 0.0  # a line across the paper
    ov = region_overlay(regions, sketch)
    assert (ov[0] == 0).all() and (ov[5, 5] == 255).all()
    with pytest.raises(InputError, match=r"^sketch: shape \(3, 3\) does not match"):
        region_overlay(regions, np.ones((3, 3)))


def test_field_image_maps_range_ends_and_masks_to_white():
    v = np.array([[0.0, 1.0, 2.0]], np.float32)
    img = field_image(v, vmin=0.0, vmax=2.0, cmap="viridis",
                      mask=np.array([[True, True, False]]))
    assert img.shape == (1, 3, 3) and img.dtype == np.uint8
    assert (img[0, 2] == 255).all()
    # viridis runs from dark purple (blue > red) to light yellow (red > blue)
    lo, mid = img[0, 0].astype(int), img[0, 1].astype(int)
    assert lo[2] > lo[0] and mid.sum() > lo.sum()


def test_direction_image_opposite_angles_have_opposite_hues():
    a = np.array([[-np.pi, 0.0]], np.float32)
    img = direction_image(a)
    h = [colorsys.rgb_to_hsv(*(img[0, k] / 255.0))[0] for k in range(2)]
    assert abs(((h[1] - h[0]) % 1.0) - 0.5) < 0.02
    masked = direction_image(a, mask=np.array([[True, False]]))
    assert (masked[0, 1] == 255).all()
