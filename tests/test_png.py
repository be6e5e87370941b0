"""The band-by-band PNG writer: what Pillow reads back is what went in, and an
image fed too few or too many rows is an error, not a short file."""

import numpy as np
import pytest
from PIL import Image

from tanspace.render.png import PngStream


@pytest.mark.parametrize("channels", [1, 3])
def test_round_trip_in_bands(tmp_path, channels):
    rng = np.random.default_rng(channels)
    shape = (37, 23, 3) if channels == 3 else (37, 23)
    img = rng.integers(0, 256, shape, dtype=np.uint8)
    with PngStream(tmp_path / "x.png", 23, 37, channels) as png:
        for r in range(0, 37, 10):
            png.rows(img[r : r + 10])
    back = Image.open(tmp_path / "x.png")
    back.load()  # decodes every chunk, checking their CRCs
    assert back.mode == ("RGB" if channels == 3 else "L")
    np.testing.assert_equal(np.asarray(back), img)


def test_missing_rows_are_an_error(tmp_path):
    png = PngStream(tmp_path / "x.png", 4, 4, 3)
    png.rows(np.zeros((3, 4, 3), np.uint8))
    with pytest.raises(ValueError, match="3 of 4 rows"):
        png.close()


def test_extra_rows_are_an_error(tmp_path):
    png = PngStream(tmp_path / "x.png", 4, 2, 1)
    png.rows(np.zeros((2, 4), np.uint8))
    with pytest.raises(ValueError, match="more than 2 rows"):
        png.rows(np.zeros((1, 4), np.uint8))
    png.close()
    assert Image.open(tmp_path / "x.png").size == (4, 2)
