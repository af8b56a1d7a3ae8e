"""A run's figures in the style of the seed paper (Figures 9-13, 17, 18), drawn with Pillow alone.

``wisardq run`` writes four figures per run. With matplotlib they were most of a warm run: 0.3 s to
import it and 0.4 s to lay out and render four PNGs (docs/benchmarks.md, "Start-up"). These
need only Pillow (already matplotlib's own dependency): its import takes a few milliseconds and a
figure renders in a few more. Lines are drawn at :data:`SUPERSAMPLE` times the size and reduced,
which smooths them as an anti-aliasing renderer would. Plotting only, no logic; the multi-panel
report figures stay in :mod:`wisardq.output.plots` (matplotlib).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from wisardq.encoding import COLS, ROWS
from wisardq.sim.world import World

SUPERSAMPLE = 2
BLUE, RED, GREEN, PURPLE, ORANGE = "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"
SERIES_COLOURS = (BLUE, ORANGE, GREEN, RED, PURPLE, "#8c564b", "#e377c2", "#7f7f7f")
GRID = "#e0e0e0"
SOLID = "#bfbfbf"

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
    return f"{v:g}" if abs(v) < 1e6 else f"{v:.3g}"


class Canvas:
    """One figure: a white image drawn at SUPERSAMPLE times its size, one set of axes, a title."""

    def __init__(self, width: int, height: int) -> None:
        self.s = SUPERSAMPLE
        self.size = (width, height)
        self.image = Image.new("RGB", (width * self.s, height * self.s), "white")
        self.draw = ImageDraw.Draw(self.image)

    def text(self, xy: tuple[float, float], s: str, size: int = 11, anchor: str = "mm", fill: str = "black") -> None:
        self.draw.text((xy[0] * self.s, xy[1] * self.s), s, font=font(size), fill=fill, anchor=anchor)

    def vertical_text(self, xy: tuple[float, float], s: str, size: int = 11) -> None:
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

    def px(self, x: np.ndarray | float, y: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Data coordinates to supersampled pixels."""
        left, top, right, bottom = self.box
        s = self.c.s
        fx = (np.asarray(x, dtype=float) - self.xlim[0]) / (self.xlim[1] - self.xlim[0] or 1.0)
        fy = (np.asarray(y, dtype=float) - self.ylim[0]) / (self.ylim[1] - self.ylim[0] or 1.0)
        return (left + fx * (right - left)) * s, (bottom - fy * (bottom - top)) * s

    def frame(self, xlabel: str, ylabel: str, grid: bool = True) -> None:
        left, top, right, bottom = self.box
        d, s = self.c.draw, self.c.s
        for v in nice_ticks(*self.xlim):
            x, _ = self.px(v, self.ylim[0])
            if grid:
                d.line([(float(x), top * s), (float(x), bottom * s)], fill=GRID, width=s)
            d.line([(float(x), bottom * s), (float(x), (bottom + 4) * s)], fill="black", width=s)
            self.c.text((float(x) / s, bottom + 12), _label(v), size=10)
        for v in nice_ticks(*self.ylim):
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
        width = max(self.c.draw.textlength(label, font=f) for label, _, _ in entries) / s + 34
        height = 15 * len(entries) + 6
        left, top, right, bottom = self.box
        x0 = right - width - 6 if "right" in corner else left + 6
        y0 = top + 6 if "upper" in corner else bottom - height - 6
        self.c.draw.rectangle([x0 * s, y0 * s, (x0 + width) * s, (y0 + height) * s], fill="white", outline="#cccccc",
                              width=s)  # fmt: skip
        for k, (label, colour, mark) in enumerate(entries):
            cy = y0 + 10 + 15 * k
            if mark == "line":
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
) -> None:
    """The path over the world with hits marked (Figures 10 and 12).

    ``hits[i]`` marks a hit at ``poses[i + 1]``. A long run passes a sample of its path instead, with
    the hit marks to draw as ``hit_at`` (x, y rows) and the number of hits as ``n_hits`` (wisardq.loop.tally).
    """
    n_hits = int(np.sum(hits)) if n_hits is None else n_hits
    width = 700
    plot_w = width - 100
    plot_h = plot_w * world.height / world.width
    canvas = Canvas(width, int(plot_h + 110))
    ax = Axes(canvas, (75, 40, 75 + plot_w, 40 + plot_h), (-0.05, world.width + 0.05), (-0.05, world.height + 0.05))
    ax.frame("x (m)", "y (m)", grid=False)
    for poly in world.solids():
        ax.polygon(poly, fill=SOLID)
    for cx, cy, r in world.circles:
        ax.circle(cx, cy, r, fill=SOLID, outline="black")
    for x0, y0, x1, y1 in world.segments:
        ax.polyline(np.array([x0, x1]), np.array([y0, y1]), "black", width=1.6)
    ax.polyline(poses[:, 0], poses[:, 1], BLUE, width=0.9)
    if hit_at is None:
        hit_at = poses[1:][np.asarray(hits, dtype=bool)]
    hx, hy = ax.px(hit_at[:, 0], hit_at[:, 1])
    s = canvas.s
    for x, y in zip(hx.tolist(), hy.tolist(), strict=True):
        for d in (-3.5 * s, 3.5 * s):
            canvas.draw.line([x - d, y - 3.5 * s, x + d, y + 3.5 * s], fill=RED, width=s + 1)
    ax.circle(poses[0, 0], poses[0, 1], radius, fill=None, outline=GREEN, width=1.5)
    ax.circle(poses[-1, 0], poses[-1, 1], radius, fill=None, outline=PURPLE, width=1.5)
    ax.legend([("path", BLUE, "line"), (f"hits ({n_hits})", RED, "x"), ("start", GREEN, "circle"),
               ("end", PURPLE, "circle")])  # fmt: skip
    canvas.text((width / 2, 20), title, size=12)
    canvas.save(path)


def curves(
    path: Path,
    series: Sequence[tuple[str, Sequence[float] | np.ndarray]],
    ylabel: str,
    title: str,
    x: Sequence[int] | np.ndarray | None = None,
    band: tuple[np.ndarray, np.ndarray] | None = None,
) -> None:
    """Curves against run cycles (states: Figures 11, 13, 17; hits: Figure 18), optionally a min-max band."""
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
    canvas.save(path)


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


def patterns(path: Path, images: Sequence[np.ndarray], title: str, shape: tuple[int, int] = (ROWS, COLS)) -> None:
    """The 6x5 mental image of every invented state (Figure 9): 1 = the class saw that cell set.

    Cells are shaded from light grey (never set) to black (always set); each state's grid is framed
    and labelled with its number. A robot file's pattern (issue 27) is drawn as ``shape``, a row per
    sensor.
    """
    tall, wide = shape
    cell = 16 if shape[0] * shape[1] <= 64 else 6  # a rich pattern in smaller cells
    cols = min(10, max(1, len(images)))
    mosaic = pattern_mosaic(images, cols, shape=shape)
    n_rows = (mosaic.shape[0] + 1) // (tall + 1)
    tile_w, tile_h = wide * cell, tall * cell
    gap_x, gap_y = 14, 26
    width = max(cols * (tile_w + gap_x) + 20, 420)
    canvas = Canvas(width, 50 + n_rows * (tile_h + gap_y) + 10)
    s = canvas.s
    x0 = (width - (cols * (tile_w + gap_x) - gap_x)) / 2
    light = np.array([0xE8, 0xE8, 0xE8], dtype=float)
    for k, image in enumerate(images):
        r, c = divmod(k, cols)
        left, top = x0 + c * (tile_w + gap_x), 50 + gap_y + r * (tile_h + gap_y) - 10
        values = np.asarray(image, dtype=float).reshape(tall, wide)
        for i in range(tall):
            for j in range(wide):
                rgb = tuple(int(v) for v in np.rint(light * (1.0 - values[i, j])))
                canvas.draw.rectangle([(left + j * cell) * s, (top + i * cell) * s, (left + (j + 1) * cell) * s - 1,
                                       (top + (i + 1) * cell) * s - 1], fill=rgb)  # fmt: skip
        canvas.draw.rectangle([left * s, top * s, (left + tile_w) * s, (top + tile_h) * s], outline="#666666", width=s)
        canvas.text((left + tile_w / 2, top - 8), f"state {k}", size=9)
    canvas.text((width / 2, 18), title, size=12)
    canvas.save(path)
