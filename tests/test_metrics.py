"""Metrics: angles, LSB errors, band summaries."""

import numpy as np

from tanspace.model.metrics import BANDS, angle_deg, band_index, lsb_error, summarize, summarize_bands


def test_angles():
    u = np.array([[1.0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 0, 0]])
    v = np.array([[1.0, 0, 0], [0, 1, 0], [-1, 0, 0], [1, 0, 0]])
    a = angle_deg(u, v)
    np.testing.assert_allclose(a[:3], [0, 90, 180])
    assert np.isnan(a[3])
    tiny = np.array([[1.0, 1e-9, 0]])
    np.testing.assert_allclose(angle_deg(tiny, u[:1]), np.degrees(1e-9), rtol=1e-6)


def test_summaries():
    x = np.arange(1001, dtype=float)
    s = summarize(x)
    assert s["max"] == 1000 and s["mean"] == 500 and abs(s["p99"] - 990) < 1e-9
    assert summarize(np.array([np.nan, 1.0]))["nan"] == 1
    ny = np.array([0.0, 0.5, 0.95, 0.995, 0.9995, 1.0, -1.2])
    np.testing.assert_equal(band_index(ny), [0, 1, 2, 3, 4, 4, 4])
    table = summarize_bands(np.ones(7), ny)
    assert next(iter(table)) == "all" and len(table) == len(BANDS) + 1
    assert lsb_error(np.zeros((1, 3)), np.array([[0, 3 * 2**-14, 0]]), 2**-14)[0] == 3
