"""Figures: the pattern mosaic puts each state's 6x5 image in its own tile."""

import numpy as np

from wisardq.plots import pattern_mosaic


def test_mosaic_places_every_state_in_its_tile():
    images = [np.full(30, k / 12) for k in range(12)]
    m = pattern_mosaic(images, cols=5)
    assert m.shape == (3 * 7 - 1, 5 * 6 - 1)  # 3 rows x 5 tiles of 6x5 with 1-cell gaps
    for k in range(12):
        r, c = divmod(k, 5)
        assert np.all(m[r * 7 : r * 7 + 6, c * 6 : c * 6 + 5] == k / 12)
    assert np.isnan(m[6, :]).all() and np.isnan(m[:, 5]).all()  # gaps
    assert np.isnan(m[14:, 12:]).all()  # the tiles after the last state stay empty
