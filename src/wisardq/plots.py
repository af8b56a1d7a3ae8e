"""Figures of a run, in the style of the seed paper (Figures 9-13, 17, 18). Plotting only: no logic.

Figures are built with matplotlib's object API (``Figure``, not pyplot): no global figure state,
nothing to close, rendering through Agg on a headless machine, and pyplot's import is skipped.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import LinearSegmentedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle

from wisardq.encoding import COLS, ROWS
from wisardq.sim.world import World

DPI = 110


def draw_world(ax: Axes, world: World) -> None:
    for x0, y0, x1, y1 in world.segments:
        ax.plot([x0, x1], [y0, y1], color="black", lw=1.6, solid_capstyle="round")
    for poly in world.solids():
        ax.add_patch(Polygon(poly, closed=True, facecolor="0.75", edgecolor="black", lw=1.0))
    for cx, cy, r in world.circles:
        ax.add_patch(Circle((cx, cy), r, facecolor="0.75", edgecolor="black", lw=1.0))
    ax.set_xlim(-0.05, world.width + 0.05)
    ax.set_ylim(-0.05, world.height + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def trace(path: Path, world: World, poses: np.ndarray, hits: np.ndarray, radius: float, title: str) -> None:
    """The path over the world with hits marked (Figures 10 and 12)."""
    fig = Figure(figsize=(7, 7 * world.height / world.width + 0.6), dpi=DPI)
    ax = fig.subplots()
    draw_world(ax, world)
    ax.plot(poses[:, 0], poses[:, 1], color="tab:blue", lw=0.9, alpha=0.8, label="path")
    hit_at = poses[1:][hits]
    ax.scatter(hit_at[:, 0], hit_at[:, 1], s=18, color="tab:red", marker="x", zorder=3, label=f"hits ({hits.sum()})")
    ax.add_patch(Circle((poses[0, 0], poses[0, 1]), radius, fill=False, edgecolor="tab:green", lw=1.5, label="start"))
    ax.add_patch(Circle((poses[-1, 0], poses[-1, 1]), radius, fill=False, edgecolor="tab:purple", lw=1.5, label="end"))
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, format="png")


def curves(
    path: Path,
    series: Sequence[tuple[str, Sequence[float] | np.ndarray]],
    ylabel: str,
    title: str,
    x: Sequence[int] | np.ndarray | None = None,
    band: tuple[np.ndarray, np.ndarray] | None = None,
) -> None:
    """Curves against run cycles (states: Figures 11, 13, 17; hits: Figure 18)."""
    fig = Figure(figsize=(6.4, 3.6), dpi=DPI)
    ax = fig.subplots()
    for label, ys in series:
        xs = np.arange(1, len(ys) + 1) if x is None else np.asarray(x)
        ax.plot(xs, ys, lw=1.6, label=label)
    if band is not None:
        xs = np.arange(1, len(band[0]) + 1) if x is None else np.asarray(x)
        ax.fill_between(xs, band[0], band[1], alpha=0.2, label="min-max over seeds")
    ax.set_xlabel("run cycles")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format="png")


def banded_curves(
    path: Path,
    x: Sequence[int] | np.ndarray,
    panels: Sequence[tuple[str, Sequence[tuple[str, np.ndarray, np.ndarray, np.ndarray]]]],
    title: str,
    band_label: str = "band over seeds",
) -> None:
    """Side-by-side panels of curves against run cycles, each ``(label, mean, lo, hi)`` with its band
    (learning curves of ``wisardq compare --presets``)."""
    fig = Figure(figsize=(5.2 * len(panels), 3.8), dpi=DPI)
    axes = np.atleast_1d(fig.subplots(1, len(panels)))
    xs = np.asarray(x)
    for ax, (ylabel, series) in zip(axes, panels, strict=True):
        for k, (label, mean, lo, hi) in enumerate(series):
            colour = f"C{k % 10}"
            ax.plot(xs, mean, lw=1.6, color=colour, marker="o", ms=2.5, label=label)
            ax.fill_between(xs, lo, hi, color=colour, alpha=0.18, lw=0)
        ax.set_xlabel("run cycles (end of block)")
        ax.set_ylabel(ylabel)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, title=f"mean; shaded: {band_label}", title_fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png")


def pattern_mosaic(images: Sequence[np.ndarray], cols: int = 10, gap: int = 1) -> np.ndarray:
    """All 6x5 images side by side in one array, NaN in the gaps (drawn as background)."""
    n = max(1, len(images))
    cols = min(cols, n)
    rows = -(-n // cols)
    out = np.full((rows * (ROWS + gap) - gap, cols * (COLS + gap) - gap), np.nan)
    for k, image in enumerate(images):
        r, c = divmod(k, cols)
        out[r * (ROWS + gap) : r * (ROWS + gap) + ROWS, c * (COLS + gap) : c * (COLS + gap) + COLS] = np.asarray(
            image, dtype=float
        ).reshape(ROWS, COLS)
    return out


def patterns(path: Path, images: Sequence[np.ndarray], title: str) -> None:
    """The 6x5 mental image of every invented state (Figure 9): 1 = the class saw that cell set.

    One image of all states (a mosaic), labelled with state numbers: one axes instead of one per
    state keeps the figure quick to draw when a robot has invented a hundred states.
    """
    cols = min(10, max(1, len(images)))
    mosaic = pattern_mosaic(images, cols)
    fig = Figure(figsize=(1.1 * cols + 0.4, 1.35 * (mosaic.shape[0] + 1) / (ROWS + 1) + 0.6), dpi=DPI)
    ax = fig.subplots()
    # cells never set are light grey, the gaps between states white, so each 6x5 grid stands out
    cmap = LinearSegmentedColormap.from_list("cells", ["#e8e8e8", "black"]).with_extremes(bad="white")
    ax.imshow(np.ma.masked_invalid(mosaic), cmap=cmap, vmin=0, vmax=1, interpolation="nearest")
    for k in range(len(images)):
        r, c = divmod(k, cols)
        ax.add_patch(Rectangle((c * (COLS + 1) - 0.5, r * (ROWS + 1) - 0.5), COLS, ROWS, fill=False, lw=0.6,
                               edgecolor="0.4"))  # fmt: skip
        ax.text(
            c * (COLS + 1) + (COLS - 1) / 2, r * (ROWS + 1) - 0.7, f"state {k}", ha="center", va="bottom", fontsize=7
        )
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    ax.set_ylim(mosaic.shape[0] - 0.5, -1.6)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png")


def score_histograms(
    path: Path, series: Sequence[tuple[str, np.ndarray, int, int]], title: str
) -> None:
    """Share of learn steps per winning score r (RAMs), one panel per (label, shares, W_min, W_max).

    The learning window is drawn on each: r <= W_min creates, W_min < r < W_max trains, r >= W_max
    is recognised (seed paper, Figures 5 and 6).
    """
    fig = Figure(figsize=(3.2 * len(series), 3.2), dpi=DPI)
    axes = fig.subplots(1, len(series), squeeze=False)[0]
    for ax, (label, shares, w_min, w_max) in zip(axes, series, strict=True):
        r = np.arange(len(shares))
        colours = ["tab:red" if v <= w_min else "tab:green" if v >= w_max else "tab:orange" for v in r]
        ax.bar(r, np.asarray(shares) * 100, color=colours)
        ax.axvline(w_min + 0.5, color="k", lw=0.8, ls="--")
        ax.axvline(w_max - 0.5, color="k", lw=0.8, ls="--")
        ax.set_yscale("log")
        ax.set_xlabel("winning score r (RAMs)")
        ax.set_ylabel("learn steps (%)")
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png")
