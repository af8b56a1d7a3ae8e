"""Figures: the pattern mosaic puts each state's 6x5 image in its own tile."""

import numpy as np

from wisardq.output.figures import pattern_mosaic


def test_mosaic_places_every_state_in_its_tile():
    images = [np.full(30, k / 12) for k in range(12)]
    m = pattern_mosaic(images, cols=5)
    assert m.shape == (3 * 7 - 1, 5 * 6 - 1)  # 3 rows x 5 tiles of 6x5 with 1-cell gaps
    for k in range(12):
        r, c = divmod(k, 5)
        assert np.all(m[r * 7 : r * 7 + 6, c * 6 : c * 6 + 5] == k / 12)
    assert np.isnan(m[6, :]).all() and np.isnan(m[:, 5]).all()  # gaps
    assert np.isnan(m[14:, 12:]).all()  # the tiles after the last state stay empty


def test_ticks_are_round_and_inside_the_range():
    from wisardq.output.figures import nice_ticks

    assert nice_ticks(0, 500) == [0, 100, 200, 300, 400, 500]
    assert nice_ticks(-0.05, 6.05) == [0, 1, 2, 3, 4, 5, 6]
    assert nice_ticks(1, 1) == [1]


def test_trace_marks_hits_in_red_and_only_then(tmp_path):
    from PIL import Image

    from wisardq.output.figures import RED, trace
    from wisardq.sim.world import load_world

    world = load_world("env1")
    poses = np.column_stack([np.linspace(1, 5, 50), np.full(50, 2.0), np.zeros(50)])
    red = tuple(int(RED[i : i + 2], 16) for i in (1, 3, 5))

    def red_pixels(hits: np.ndarray) -> int:
        trace(tmp_path / "t.png", world, poses, hits, 0.1, "t")
        px = np.asarray(Image.open(tmp_path / "t.png").convert("RGB")).reshape(-1, 3).astype(int)
        return int((np.abs(px - red).sum(axis=1) < 60).sum())

    none = np.zeros(49, dtype=bool)
    some = none.copy()
    some[[5, 20, 40]] = True
    assert red_pixels(none) < 30  # only the legend's mark
    assert red_pixels(some) > red_pixels(none) + 30


def test_patterns_draw_set_cells_dark_and_one_tile_per_state(tmp_path):
    from PIL import Image

    from wisardq.output.figures import patterns

    patterns(tmp_path / "p.png", [np.ones(30)], "one")
    dark_one = (np.asarray(Image.open(tmp_path / "p.png").convert("L")) < 40).sum()
    patterns(tmp_path / "p.png", [np.ones(30), np.ones(30), np.zeros(30)], "three")
    dark_three = (np.asarray(Image.open(tmp_path / "p.png").convert("L")) < 40).sum()
    assert dark_three > 1.8 * dark_one  # two all-set states, one never-set state
