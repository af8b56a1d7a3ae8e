"""Issue 26, item 5: the figures work at any run length. Each test reads the figure back from the function that
builds it (its texts, legends, axes and ticks), and where it matters the pixels it drew."""

import itertools

import numpy as np
import pytest

from wisardq.encoding import TABLE1
from wisardq.loop.session import resolve_world
from wisardq.output import figures
from wisardq.output.figures import HEAT_MAP_CYCLES, TICK_GAP_PX


def assert_ticks_readable(ax):
    for axis in ("x", "y"):
        ticks = ax.ticks(axis)
        assert len(ticks) >= 2, axis
        ordered = sorted(ticks, key=lambda t: t[2])
        assert all(b[2] - a[3] >= TICK_GAP_PX for a, b in itertools.pairwise(ordered)), (axis, ticks)
        assert all(len(label) <= 6 for _, label, _, _ in ticks), ticks  # 25k, 2.5M: no exponent, no long count
        lo, hi = ax.xlim if axis == "x" else ax.ylim
        assert all(lo <= v <= hi for v, _, _, _ in ticks)


@pytest.mark.parametrize("cycles", [40, 3_000, 50_000_000])
def test_hits_shows_the_rate_per_block_at_any_length(cycles):
    # a run that hits at 10% for its first half and 1% after: the blocks must show the drop
    x = np.unique(np.linspace(1, cycles, min(cycles, 2_000)).round().astype(np.int64))
    half = cycles // 2
    cumulative = np.where(x <= half, 0.10 * x, 0.10 * half + 0.01 * (x - half))
    canvas, ends, rates = figures.hits_figure(x, cumulative, "hits")
    assert ends[-1] == cycles and len(ends) == min(figures.HIT_BLOCKS, len(x))
    first, last = rates[ends <= half * 0.9], rates[ends - np.diff(np.concatenate([[0], ends])) >= half * 1.1]
    assert np.allclose(first, 0.10, atol=0.01) and np.allclose(last, 0.01, atol=0.002)
    assert [ax.labels for ax in canvas.axes] == [("run cycles", "cumulative hits"),
                                                 ("run cycles", "hit rate per block (%)")]  # fmt: skip
    block = round(float(np.median(np.diff(np.concatenate([[0], ends])))))
    assert canvas.legends == [["cumulative hits"], [f"hits / cycles in blocks of about {block:,} cycles"]]
    for ax in canvas.axes:
        assert_ticks_readable(ax)
    if cycles == 50_000_000:
        assert "50M" in [label for _, label, _, _ in canvas.axes[0].ticks("x")]


def test_tick_labels_of_long_runs_are_short():
    assert [figures._label(v) for v in (0, 0.5, 120, 9_999, 25_000, 2_500_000, 50_000_000, 3e9)] == [
        "0", "0.5", "120", "9999", "25k", "2.5M", "50M", "3G"]  # fmt: skip


def _walk(cycles, world):
    rng = np.random.default_rng(0)
    xy = np.cumsum(rng.normal(0, 0.05, (cycles + 1, 2)), axis=0)
    xy = np.abs((xy + world.width / 2) % (2 * world.width) - world.width)  # reflected into the world
    xy[:, 1] = np.clip(xy[:, 1], 0.01, world.height - 0.01)
    return np.column_stack([xy, np.zeros(cycles + 1)])


def test_a_trace_over_50000_cycles_is_a_visit_heat_map():
    world = resolve_world("env1")
    short, long_ = _walk(HEAT_MAP_CYCLES, world), _walk(HEAT_MAP_CYCLES + 1, world)
    hits = np.zeros(HEAT_MAP_CYCLES + 1, dtype=bool)
    hits[::1000] = True
    canvas, style = figures.trace_figure(world, short, hits[:-1], 0.15, "short")
    assert style == "path"
    assert canvas.legends == [["path", f"hits ({int(hits[:-1].sum())})", "start", "end"]]
    canvas, style = figures.trace_figure(world, long_, hits, 0.15, "long")
    assert style == "heat map"
    assert canvas.legends == [[f"visits per 0.1 m cell, log scale ({HEAT_MAP_CYCLES + 2:,} poses)",
                               f"hits: {int(hits.sum()):,}", "start", "end"]]  # fmt: skip
    assert canvas.axes[0].labels == ("x (m)", "y (m)")
    assert_ticks_readable(canvas.axes[0])
    # where the robot went most is drawn darkest, where it never went stays white
    busy = np.zeros((HEAT_MAP_CYCLES + 2, 3))
    busy[: HEAT_MAP_CYCLES // 2, :2] = (1.55, 1.55)
    busy[HEAT_MAP_CYCLES // 2 :, 0] = np.linspace(3.6, 5.9, HEAT_MAP_CYCLES + 2 - HEAT_MAP_CYCLES // 2)
    busy[HEAT_MAP_CYCLES // 2 :, 1] = 0.25
    canvas, style = figures.trace_figure(world, busy, hits, 0.15, "busy")
    img = np.asarray(canvas.image.reduce(canvas.s)).astype(int)

    def colour_at(x, y):
        px, py = canvas.axes[0].px(x, y)
        return img[int(py / canvas.s), int(px / canvas.s)]

    assert np.abs(colour_at(1.52, 1.52) - [0x08, 0x30, 0x6B]).max() <= 2  # the most visits: the darkest shade
    sparse = colour_at(4.52, 0.22)  # about a 25th of the busiest cell's visits: a lighter shade of the same blue
    assert colour_at(1.52, 1.52).sum() < sparse.sum() < 3 * 255 and sparse[2] > sparse[1] > sparse[0]
    assert colour_at(0.55, 0.55).tolist() == [255, 255, 255]  # never visited


def test_a_sampled_path_of_a_long_run_is_a_heat_map_by_its_cycles():
    world = resolve_world("env1")
    sample = _walk(2_000, world)  # a tally's sample of a 50M-cycle run
    canvas, style = figures.trace_figure(world, sample, np.zeros(0, dtype=bool), 0.15, "t",
                                         hit_at=np.zeros((0, 2)), n_hits=123_456, cycles=50_000_000)  # fmt: skip
    assert style == "heat map" and canvas.legends[0][1] == "hits: 123,456"


@pytest.mark.parametrize("kind", ["sonar13", "ev3"])
def test_the_pattern_figure_names_each_cell(kind):
    images = [np.eye(6, 5).ravel(), np.ones(30) * 0.5, np.zeros(30)]
    canvas, labels = figures.patterns_figure(images, "patterns", kind)
    assert len(labels) == 30
    if kind == "sonar13":
        sensors = {c[0] for row in TABLE1 for c in row if c is not None}
        assert {f"S{s}<=t" for s in sensors} | {f"S{s}>t" for s in sensors} <= set(labels)
        assert labels.count("0") == sum(c is None for row in TABLE1 for c in row)
        assert labels[0] == ("0" if TABLE1[0][0] is None else f"S{TABLE1[0][0][0]}"
                             f"{'<=' if TABLE1[0][0][1] == 'le' else '>'}t")  # fmt: skip
    else:
        assert {"L touch", "R touch", "US<30", "US>=30"} <= set(labels)
    key = canvas.texts[canvas.texts.index("which cell is which sensor (t: the encoder's threshold)") + 1:][:30]
    assert key == labels  # drawn row by row, as the pattern's bits
    assert [t for t in canvas.texts if t.startswith("state ")] == ["state 0", "state 1", "state 2"]


def test_curves_have_a_legend_with_the_band():
    ys = np.arange(100.0)
    canvas = figures.curves_figure([("mean over 3 seeds", ys)], "states", "t", band=(ys - 1, ys + 1))
    assert canvas.legends == [["mean over 3 seeds", "min-max over seeds"]]
    assert canvas.axes[0].labels == ("run cycles", "states")


def test_autowisard_scores_has_a_legend_and_a_panel_per_series(tmp_path):
    from wisardq.output.plots import score_histograms

    shares = np.full(16, 1 / 16)
    fig = score_histograms(tmp_path / "s.png", [("env1", shares, 9, 14), ("env2", shares, 8, 13)], "scores")
    assert (tmp_path / "s.png").stat().st_size > 0
    (legend,) = fig.legends
    texts = [t.get_text() for t in legend.get_texts()]
    assert texts == ["r <= W_min: a new state", "W_min < r < W_max: trained", "r >= W_max: recognised",
                     "the window W_min, W_max"]  # fmt: skip
    assert [ax.get_title() for ax in fig.axes] == ["env1", "env2"]
    # each bar is coloured by where its score falls in that panel's window
    reds = [sum(1 for p in ax.patches if p.get_facecolor()[:3] == (0.8392156862745098, 0.15294117647058825,
                                                                   0.1568627450980392)) for ax in fig.axes]  # fmt: skip
    assert reds == [10, 9]
