"""A run's figures in the style of the seed paper (Figures 9-13, 17, 18), drawn with Pillow alone.

``wisardq run`` writes four figures per run. With matplotlib they were most of a warm run: 0.3 s to
import it and 0.4 s to lay out and render four PNGs (docs/benchmarks.md, "Start-up"). These
need only Pillow (already matplotlib's own dependency): its import takes a few milliseconds and a
figure renders in a few more. Lines are drawn at :data:`SUPERSAMPLE` times the size and reduced,
which smooths them as an anti-aliasing renderer would. Plotting only, no logic; the multi-panel
report figures stay in :mod:`wisardq.output.plots` (matplotlib).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from wisardq.encoding import COLS, ROWS, TABLE1, TABLE4
from wisardq.sim.world import World

SUPERSAMPLE = 2
BLUE, RED, GREEN, PURPLE, ORANGE = "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"
SERIES_COLOURS = (BLUE, ORANGE, GREEN, RED, PURPLE, "#8c564b", "#e377c2", "#7f7f7f")
GRID = "#e0e0e0"
SOLID = "#bfbfbf"
HEAT_MAP_CYCLES = 50_000  # a trace figure of a longer run shows where the robot went as a visit heat map
HEAT_CELL_M = 0.1  # the heat map's cells
HIT_BLOCKS = 50  # hits.png: the hit rate in this many blocks of the run (fewer for a run of fewer cycles)
TICK_GAP_PX = 8  # the least room between two tick labels

Font = ImageFont.FreeTypeFont | ImageFont.ImageFont


@lru_cache(maxsize=8)
def font(size: int) -> Font:
    """Pillow's bundled font at ``size`` pixels of the final image."""
    return ImageFont.load_default(size=size * SUPERSAMPLE)


def nice_ticks(lo: float, hi: float, n: int = 7) -> list[float]:
    """About ``n`` round tick values (steps of 1, 2, 2.5 or 5 times a power of ten) within [lo, hi]."""
    if not hi > lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    first = math.ceil(lo / step - 1e-9) * step
    count = math.floor((hi - first) / step + 1e-9) + 1
    return [first + i * step for i in range(count)]


def _label(v: float) -> str:
    """A tick label: 0.5, 120, 25k, 2.5M, 1G (no exponents, so long runs keep short labels)."""
    for scale, suffix in ((1e9, "G"), (1e6, "M"), (1e4, "k")):
        if abs(v) >= scale:
            div = 1e3 if suffix == "k" else scale
            return f"{v / div:.4g}{suffix}"
    return f"{v:g}"


class Canvas:
    """One figure: a white image drawn at SUPERSAMPLE times its size, one set of axes, a title."""

    def __init__(self, width: int, height: int) -> None:
        self.s = SUPERSAMPLE
        self.size = (width, height)
        self.image = Image.new("RGB", (width * self.s, height * self.s), "white")
        self.draw = ImageDraw.Draw(self.image)
        self.texts: list[str] = []  # every text drawn, in order (what a test or a caller can read back)
        self.axes: list[Axes] = []
        self.legends: list[list[str]] = []  # the labels of each legend drawn

    def text(self, xy: tuple[float, float], s: str, size: int = 11, anchor: str = "mm", fill: str = "black") -> None:
        self.texts.append(s)
        self.draw.text((xy[0] * self.s, xy[1] * self.s), s, font=font(size), fill=fill, anchor=anchor)

    def vertical_text(self, xy: tuple[float, float], s: str, size: int = 11) -> None:
        self.texts.append(s)
        f = font(size)
        box = self.draw.textbbox((0, 0), s, font=f)
        tile = Image.new("RGB", (int(box[2] - box[0]) + 4, int(box[3] - box[1]) + 4), "white")
        ImageDraw.Draw(tile).text((2 - box[0], 2 - box[1]), s, font=f, fill="black")
        tile = tile.rotate(90, expand=True)
        self.image.paste(tile, (int(xy[0] * self.s - tile.width / 2), int(xy[1] * self.s - tile.height / 2)))

    def save(self, path: Path) -> None:
        # reduce() averages each SUPERSAMPLE x SUPERSAMPLE block: the anti-aliasing, at a third of a
        # Lanczos resize's cost; zlib level 3 writes files a few % larger twice as fast as level 6.
        self.image.reduce(self.s).save(path, format="PNG", compress_level=3)


class Axes:
    """A data rectangle mapped onto a pixel box of a :class:`Canvas`, with ticks, grid and labels."""

    def __init__(self, canvas: Canvas, box: tuple[float, float, float, float], xlim: tuple[float, float],
                 ylim: tuple[float, float]) -> None:  # fmt: skip
        self.c = canvas
        self.box = box  # left, top, right, bottom in final-image pixels
        self.xlim = xlim
        self.ylim = ylim
        self.labels: tuple[str, str] | None = None  # (x label, y label) once framed
        canvas.axes.append(self)

    def px(self, x: np.ndarray | float, y: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Data coordinates to supersampled pixels."""
        left, top, right, bottom = self.box
        s = self.c.s
        fx = (np.asarray(x, dtype=float) - self.xlim[0]) / (self.xlim[1] - self.xlim[0] or 1.0)
        fy = (np.asarray(y, dtype=float) - self.ylim[0]) / (self.ylim[1] - self.ylim[0] or 1.0)
        return (left + fx * (right - left)) * s, (bottom - fy * (bottom - top)) * s

    def ticks(self, axis: str) -> list[tuple[float, str, float, float]]:
        """The ticks drawn on ``axis`` ("x" or "y"): (value, label, start, end), where start-end is the span the
        label takes along the axis in final-image pixels. As many round ticks as fit without two labels
        coming within TICK_GAP_PX of each other."""
        f = font(10)
        lo, hi = self.xlim if axis == "x" else self.ylim
        for n in range(7, 1, -1):
            spans = []
            for v in nice_ticks(lo, hi, n):
                x, y = self.px(v, v)
                at = float(x if axis == "x" else y) / self.c.s
                size = (self.c.draw.textlength(_label(v), font=f) if axis == "x" else 10 * self.c.s) / self.c.s
                spans.append((v, _label(v), at - size / 2, at + size / 2))
            ordered = sorted(spans, key=lambda t: t[2])
            if all(b[2] - a[3] >= TICK_GAP_PX for a, b in itertools.pairwise(ordered)):
                return spans
        return spans[:1]

    def frame(self, xlabel: str, ylabel: str, grid: bool = True) -> None:
        left, top, right, bottom = self.box
        d, s = self.c.draw, self.c.s
        self.labels = (xlabel, ylabel)
        for v, _, _, _ in self.ticks("x"):
            x, _ = self.px(v, self.ylim[0])
            if grid:
                d.line([(float(x), top * s), (float(x), bottom * s)], fill=GRID, width=s)
            d.line([(float(x), bottom * s), (float(x), (bottom + 4) * s)], fill="black", width=s)
            self.c.text((float(x) / s, bottom + 12), _label(v), size=10)
        for v, _, _, _ in self.ticks("y"):
            _, y = self.px(self.xlim[0], v)
            if grid:
                d.line([(left * s, float(y)), (right * s, float(y))], fill=GRID, width=s)
            d.line([((left - 4) * s, float(y)), (left * s, float(y))], fill="black", width=s)
            self.c.text((left - 7, float(y) / s), _label(v), size=10, anchor="rm")
        d.rectangle([left * s, top * s, right * s, bottom * s], outline="black", width=s)
        self.c.text(((left + right) / 2, bottom + 30), xlabel, size=11)
        self.c.vertical_text((left - 48, (top + bottom) / 2), ylabel, size=11)

    def polyline(self, xs: np.ndarray, ys: np.ndarray, colour: str, width: float = 1.6) -> None:
        px, py = self.px(xs, ys)
        if len(px) == 1:
            px, py = np.repeat(px, 2), np.repeat(py, 2)
        self.c.draw.line(list(zip(px.tolist(), py.tolist(), strict=True)), fill=colour,
                         width=max(1, round(width * self.c.s)), joint="curve")  # fmt: skip

    def polygon(self, xy: np.ndarray, fill: str | None, outline: str = "black") -> None:
        px, py = self.px(xy[:, 0], xy[:, 1])
        self.c.draw.polygon(list(zip(px.tolist(), py.tolist(), strict=True)), fill=fill, outline=outline,
                            width=self.c.s)  # fmt: skip

    def circle(self, x: float, y: float, r: float, fill: str | None, outline: str, width: float = 1.0) -> None:
        (x0, x1), (y1, y0) = self.px(np.array([x - r, x + r]), np.array([y - r, y + r]))
        self.c.draw.ellipse([float(x0), float(y0), float(x1), float(y1)], fill=fill, outline=outline,
                            width=max(1, round(width * self.c.s)))  # fmt: skip

    def legend(self, entries: Sequence[tuple[str, str, str]], corner: str = "upper right") -> None:
        """Entries (label, colour, mark: 'line', 'x' or 'circle') in a framed box in a corner."""
        s = self.c.s
        f = font(9)
        self.c.legends.append([label for label, _, _ in entries])
        width = max(self.c.draw.textlength(label, font=f) for label, _, _ in entries) / s + 34
        height = 15 * len(entries) + 6
        left, top, right, bottom = self.box
        x0 = right - width - 6 if "right" in corner else left + 6
        y0 = top + 6 if "upper" in corner else bottom - height - 6
        self.c.draw.rectangle([x0 * s, y0 * s, (x0 + width) * s, (y0 + height) * s], fill="white", outline="#cccccc",
                              width=s)  # fmt: skip
        for k, (label, colour, mark) in enumerate(entries):
            cy = y0 + 10 + 15 * k
            if mark == "none":
                pass
            elif mark == "line":
                self.c.draw.line([(x0 + 5) * s, cy * s, (x0 + 23) * s, cy * s], fill=colour, width=2 * s)
            elif mark == "x":
                for dx in (-3, 3):
                    self.c.draw.line([(x0 + 14 - dx) * s, (cy - 3) * s, (x0 + 14 + dx) * s, (cy + 3) * s],
                                     fill=colour, width=s + 1)  # fmt: skip
            else:
                self.c.draw.ellipse([(x0 + 9) * s, (cy - 5) * s, (x0 + 19) * s, (cy + 5) * s], outline=colour,
                                    width=s + 1)  # fmt: skip
            self.c.text((x0 + 28, cy), label, size=9, anchor="lm")


def trace(
    path: Path,
    world: World,
    poses: np.ndarray,
    hits: np.ndarray,
    radius: float,
    title: str,
    *,
    hit_at: np.ndarray | None = None,
    n_hits: int | None = None,
    cycles: int | None = None,
) -> str:
    """The path over the world with hits marked (Figures 10 and 12), saved at ``path``; returns what it drew,
    "path" or "heat map" (:func:`trace_figure` draws it)."""
    canvas, style = trace_figure(world, poses, hits, radius, title, hit_at=hit_at, n_hits=n_hits, cycles=cycles)
    canvas.save(path)
    return style


def trace_figure(
    world: World,
    poses: np.ndarray,
    hits: np.ndarray,
    radius: float,
    title: str,
    *,
    hit_at: np.ndarray | None = None,
    n_hits: int | None = None,
    cycles: int | None = None,
) -> tuple[Canvas, str]:
    """The figure of :func:`trace`, not saved, and what it drew ("path" or "heat map").

    ``hits[i]`` marks a hit at ``poses[i + 1]``. A long run passes a sample of its path instead, with
    the hit marks to draw as ``hit_at`` (x, y rows) and the number of hits as ``n_hits`` (wisardq.loop.tally).
    A run of more than :data:`HEAT_MAP_CYCLES` ``cycles`` (default: the rows of ``poses`` less one)
    would draw its path as a solid block: it gets a heat map of the poses' visits per
    :data:`HEAT_CELL_M` cell instead (of its evenly spaced sample, for a sampled path).
    """
    n_hits = int(np.sum(hits)) if n_hits is None else n_hits
    cycles = poses.shape[0] - 1 if cycles is None else cycles
    style = "heat map" if cycles > HEAT_MAP_CYCLES else "path"
    width = 700
    plot_w = width - 100
    plot_h = plot_w * world.height / world.width
    canvas = Canvas(width, int(plot_h + 110))
    ax = Axes(canvas, (75, 40, 75 + plot_w, 40 + plot_h), (-0.05, world.width + 0.05), (-0.05, world.height + 0.05))
    ax.frame("x (m)", "y (m)", grid=False)
    if style == "heat map":
        heat_map(ax, world, poses)  # under the obstacles, which stay grey
    for poly in world.solids():
        ax.polygon(poly, fill=SOLID)
    for cx, cy, r in world.circles:
        ax.circle(cx, cy, r, fill=SOLID, outline="black")
    for x0, y0, x1, y1 in world.segments:
        ax.polyline(np.array([x0, x1]), np.array([y0, y1]), "black", width=1.6)
    s = canvas.s
    if style == "path":
        ax.polyline(poses[:, 0], poses[:, 1], BLUE, width=0.9)
        if hit_at is None:
            hit_at = poses[1:][np.asarray(hits, dtype=bool)]
        hx, hy = ax.px(hit_at[:, 0], hit_at[:, 1])
        for x, y in zip(hx.tolist(), hy.tolist(), strict=True):
            for d in (-3.5 * s, 3.5 * s):
                canvas.draw.line([x - d, y - 3.5 * s, x + d, y + 3.5 * s], fill=RED, width=s + 1)
    ax.circle(poses[0, 0], poses[0, 1], radius, fill=None, outline=GREEN, width=1.5)
    ax.circle(poses[-1, 0], poses[-1, 1], radius, fill=None, outline=PURPLE, width=1.5)
    if style == "path":
        first = [("path", BLUE, "line"), (f"hits ({n_hits})", RED, "x")]
    else:
        first = [(f"visits per {HEAT_CELL_M:g} m cell, log scale ({poses.shape[0]:,} poses)", HEAT_DARK, "line"),
                 (f"hits: {n_hits:,}", RED, "none")]  # fmt: skip
    ax.legend([*first, ("start", GREEN, "circle"), ("end", PURPLE, "circle")])
    canvas.text((width / 2, 20), title, size=12)
    return canvas, style


HEAT_DARK = "#08306b"  # the heat map's most visited cells; white the ones never visited


def heat_map(ax: Axes, world: World, poses: np.ndarray) -> None:
    """Cells of HEAT_CELL_M shaded by the log of the poses in each, from white (none) to HEAT_DARK."""
    nx, ny = max(1, math.ceil(world.width / HEAT_CELL_M)), max(1, math.ceil(world.height / HEAT_CELL_M))
    counts, _, _ = np.histogram2d(poses[:, 0], poses[:, 1], bins=(nx, ny),
                                  range=((0.0, nx * HEAT_CELL_M), (0.0, ny * HEAT_CELL_M)))  # fmt: skip
    top = float(counts.max())
    if top <= 0:
        return
    level = np.log1p(counts) / math.log1p(top)
    dark = np.array([0x08, 0x30, 0x6B], dtype=float)
    for i, j in zip(*np.nonzero(counts), strict=True):
        rgb = tuple(int(v) for v in np.rint(255.0 + (dark - 255.0) * (0.15 + 0.85 * level[i, j])))
        (x0, x1), (y1, y0) = ax.px(np.array([i, i + 1]) * HEAT_CELL_M, np.array([j, j + 1]) * HEAT_CELL_M)
        ax.c.draw.rectangle([float(x0), float(y0), float(x1) - 1, float(y1) - 1], fill=rgb)


def curves(
    path: Path,
    series: Sequence[tuple[str, Sequence[float] | np.ndarray]],
    ylabel: str,
    title: str,
    x: Sequence[int] | np.ndarray | None = None,
    band: tuple[np.ndarray, np.ndarray] | None = None,
) -> None:
    """Curves against run cycles (states: Figures 11, 13, 17; hits: Figure 18), optionally a min-max band,
    saved at ``path`` (:func:`curves_figure` draws it)."""
    curves_figure(series, ylabel, title, x, band).save(path)


def curves_figure(
    series: Sequence[tuple[str, Sequence[float] | np.ndarray]],
    ylabel: str,
    title: str,
    x: Sequence[int] | np.ndarray | None = None,
    band: tuple[np.ndarray, np.ndarray] | None = None,
) -> Canvas:
    """The figure of :func:`curves`, not saved."""
    canvas = Canvas(700, 400)
    lines = []
    for label, ys in series:
        xs = np.arange(1, len(ys) + 1) if x is None else np.asarray(x)
        lines.append((label, np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)))
    ys_all = [v for _, _, ys in lines for v in (ys.min(), ys.max())] + (
        [float(np.min(band[0])), float(np.max(band[1]))] if band is not None else [])  # fmt: skip
    x_all = [v for _, xs, _ in lines for v in (xs.min(), xs.max())]
    lo, hi = min(ys_all), max(ys_all)
    pad = 0.05 * (hi - lo or 1.0)
    xlo, xhi = min(x_all), max(x_all)
    xpad = 0.02 * (xhi - xlo or 1.0)
    ax = Axes(canvas, (80, 40, 680, 345), (xlo - xpad, xhi + xpad), (lo - pad, hi + pad))
    ax.frame("run cycles", ylabel)
    legend = []
    if band is not None:
        bx = np.arange(1, len(band[0]) + 1) if x is None else np.asarray(x, dtype=float)
        px, py_lo = ax.px(bx, band[0])
        _, py_hi = ax.px(bx, band[1])
        layer = Image.new("RGBA", canvas.image.size, (0, 0, 0, 0))
        pts = list(zip(px.tolist(), py_hi.tolist(), strict=True)) + list(zip(px[::-1].tolist(), py_lo[::-1].tolist(),
                                                                             strict=True))  # fmt: skip
        ImageDraw.Draw(layer).polygon(pts, fill=(31, 119, 180, 51))
        canvas.image.paste(layer, (0, 0), layer)
        legend.append(("min-max over seeds", "#a5c8e1", "line"))
    for k, (label, xs, ys) in enumerate(lines):
        colour = SERIES_COLOURS[k % len(SERIES_COLOURS)]
        ax.polyline(xs, ys, colour, width=1.6)
        legend.insert(k, (label, colour, "line"))
    ax.legend(legend, corner="lower right" if lines and lines[0][2][-1] >= lines[0][2][0] else "upper right")
    canvas.text((380, 20), title, size=12)
    return canvas


def block_rates(x: np.ndarray, cumulative: np.ndarray, blocks: int = HIT_BLOCKS) -> tuple[np.ndarray, np.ndarray]:
    """(block ends, rate in each block) of a cumulative count sampled at cycles ``x`` (1-based, increasing):
    about ``blocks`` blocks of the run, each rate the count's rise over the block's cycles."""
    xs = np.concatenate([[0.0], np.asarray(x, dtype=float)])
    ys = np.concatenate([[0.0], np.asarray(cumulative, dtype=float)])
    edges = np.unique(np.linspace(0, xs.size - 1, min(blocks, xs.size - 1) + 1).round().astype(np.int64))
    return xs[edges[1:]], np.diff(ys[edges]) / np.diff(xs[edges])


def hits(path: Path, x: Sequence[int] | np.ndarray, cumulative: Sequence[int] | np.ndarray, title: str,
         blocks: int = HIT_BLOCKS) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Hits against run cycles (Figure 18): the cumulative count above, the hit rate per block below.

    Returns the blocks drawn (their last cycles and rates), as :func:`block_rates` gives them
    (:func:`hits_figure` draws it).
    """
    canvas, ends, rates = hits_figure(x, cumulative, title, blocks)
    canvas.save(path)
    return ends, rates


def hits_figure(x: Sequence[int] | np.ndarray, cumulative: Sequence[int] | np.ndarray, title: str,
                blocks: int = HIT_BLOCKS) -> tuple[Canvas, np.ndarray, np.ndarray]:  # fmt: skip
    """The figure of :func:`hits`, not saved, and the blocks it drew."""
    canvas = Canvas(700, 600)
    xs, ys = np.asarray(x, dtype=float), np.asarray(cumulative, dtype=float)
    xpad = 0.02 * (xs.max() - 0 or 1.0)
    xlim = (-xpad, xs.max() + xpad)
    top = Axes(canvas, (80, 40, 680, 270), xlim, (-0.05 * (ys.max() or 1.0), 1.05 * (ys.max() or 1.0)))
    top.frame("run cycles", "cumulative hits")
    top.polyline(np.concatenate([[0.0], xs]), np.concatenate([[0.0], ys]), BLUE, width=1.6)
    top.legend([("cumulative hits", BLUE, "line")], corner="lower right")
    ends, rates = block_rates(xs, ys, blocks)
    peak = float(rates.max()) * 100 if rates.size else 0.0
    bottom = Axes(canvas, (80, 340, 680, 545), xlim, (0.0, 1.08 * (peak or 1.0)))
    bottom.frame("run cycles", "hit rate per block (%)")
    starts = np.concatenate([[0.0], ends[:-1]])
    for a, b, r in zip(starts.tolist(), ends.tolist(), rates.tolist(), strict=True):
        (x0, x1), (y0, y1) = bottom.px(np.array([a, b]), np.array([r * 100, 0.0]))
        canvas.draw.rectangle([float(x0), float(y0), max(float(x0), float(x1) - canvas.s), float(y1)], fill=ORANGE)
    size = int(round(float(np.median(np.diff(np.concatenate([[0.0], ends]))))) if ends.size else 0)
    bottom.legend([(f"hits / cycles in blocks of about {size:,} cycles", ORANGE, "line")])
    canvas.text((380, 20), title, size=12)
    return canvas, ends, rates


def pattern_mosaic(images: Sequence[np.ndarray], cols: int = 10, gap: int = 1,
                   shape: tuple[int, int] = (ROWS, COLS)) -> np.ndarray:  # fmt: skip
    """All 6x5 images (or ``shape``'s: a robot file's pattern, issue 27) side by side in one array, NaN in the
    gaps (drawn as background)."""
    tall, wide = shape
    n = max(1, len(images))
    cols = min(cols, n)
    rows = -(-n // cols)
    out = np.full((rows * (tall + gap) - gap, cols * (wide + gap) - gap), np.nan)
    for k, image in enumerate(images):
        r, c = divmod(k, cols)
        out[r * (tall + gap) : r * (tall + gap) + tall, c * (wide + gap) : c * (wide + gap) + wide] = np.asarray(
            image, dtype=float
        ).reshape(tall, wide)
    return out


def cell_labels(kind: str = "sonar13") -> list[str]:
    """What each of the 30 cells says, row by row: ``S3<=t`` / ``S3>t`` (Table 1: sonar S3 within or beyond the
    threshold), ``L``/``R`` (Table 4: the left or right bumper pressed), ``X``/``Y`` (the ultrasonic under / not
    under 30 cm), ``0`` (a cell fixed at 0)."""
    if kind == "sonar13":
        return ["0" if c is None else f"S{c[0]}{'<=' if c[1] == 'le' else '>'}t" for row in TABLE1 for c in row]
    return [{"L": "L touch", "R": "R touch", "X": "US<30", "Y": "US>=30", "0": "0"}[ch] for row in TABLE4 for ch in row]


def patterns(path: Path, images: Sequence[np.ndarray], title: str, kind: str = "sonar13",
             shape: tuple[int, int] = (ROWS, COLS)) -> list[str]:  # fmt: skip
    """The 6x5 mental image of every invented state (Figure 9): 1 = the class saw that cell set.

    Cells are shaded from light grey (never set) to black (always set); each state's grid is framed
    and labelled with its number. A key above them names each cell's sensor (:func:`cell_labels` of the
    robot ``kind``: Table 1 or Table 4); it returns those labels (:func:`patterns_figure` draws it). A robot
    file's pattern (issue 27) is drawn as ``shape``, a row per sensor, without the key.
    """
    canvas, labels = patterns_figure(images, title, kind, shape)
    canvas.save(path)
    return labels


def patterns_figure(images: Sequence[np.ndarray], title: str, kind: str = "sonar13",
                    shape: tuple[int, int] = (ROWS, COLS)) -> tuple[Canvas, list[str]]:  # fmt: skip
    """The figure of :func:`patterns`, not saved, and the key's labels (none for a robot file's pattern)."""
    tall, wide = shape
    cell = 16 if tall * wide <= 64 else 6  # a rich pattern in smaller cells
    keyed = shape == (ROWS, COLS) and kind in ("sonar13", "ev3")  # Table 1 or 4: each cell has a name
    cols = min(10, max(1, len(images)))
    mosaic = pattern_mosaic(images, cols, shape=shape)
    n_rows = (mosaic.shape[0] + 1) // (tall + 1)
    tile_w, tile_h = wide * cell, tall * cell
    gap_x, gap_y = 14, 26
    key_cell_w, key_cell_h = 52, 17
    key_h = ROWS * key_cell_h + 34 if keyed else 0
    # wide enough for the title too, which names what ran (a run of few states is a narrow mosaic)
    width = max(cols * (tile_w + gap_x) + 20, 420, COLS * key_cell_w + 40 if keyed else 0,
                math.ceil(font(12).getlength(title) / SUPERSAMPLE) + 40)
    canvas = Canvas(width, 50 + key_h + n_rows * (tile_h + gap_y) + 10)
    s = canvas.s
    labels = cell_labels(kind) if keyed else []
    if keyed:
        key_left, key_top = (width - COLS * key_cell_w) / 2, 44
        canvas.text((width / 2, key_top), "which cell is which sensor (t: the encoder's threshold)", size=9)
        for i in range(ROWS):
            for j in range(COLS):
                x0, y0 = key_left + j * key_cell_w, key_top + 10 + i * key_cell_h
                canvas.draw.rectangle([x0 * s, y0 * s, (x0 + key_cell_w) * s, (y0 + key_cell_h) * s],
                                      outline="#999999", fill="#f4f4f4", width=s)  # fmt: skip
                canvas.text((x0 + key_cell_w / 2, y0 + key_cell_h / 2), labels[i * COLS + j], size=9)
    x0 = (width - (cols * (tile_w + gap_x) - gap_x)) / 2
    light = np.array([0xE8, 0xE8, 0xE8], dtype=float)
    for k, image in enumerate(images):
        r, c = divmod(k, cols)
        left, top = x0 + c * (tile_w + gap_x), 50 + key_h + gap_y + r * (tile_h + gap_y) - 10
        values = np.asarray(image, dtype=float).reshape(tall, wide)
        for i in range(tall):
            for j in range(wide):
                rgb = tuple(int(v) for v in np.rint(light * (1.0 - values[i, j])))
                canvas.draw.rectangle([(left + j * cell) * s, (top + i * cell) * s, (left + (j + 1) * cell) * s - 1,
                                       (top + (i + 1) * cell) * s - 1], fill=rgb)  # fmt: skip
        canvas.draw.rectangle([left * s, top * s, (left + tile_w) * s, (top + tile_h) * s], outline="#666666", width=s)
        canvas.text((left + tile_w / 2, top - 8), f"state {k}", size=9)
    canvas.text((width / 2, 18), title, size=12)
    return canvas, labels
