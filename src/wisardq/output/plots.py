"""Multi-panel report figures (learning curves with bands, score histograms). Plotting only: no logic.

A run's own figures (trace, states, hits, patterns) are :mod:`wisardq.output.figures`, drawn with Pillow so
``wisardq run`` never imports matplotlib. These are built with matplotlib's object API (``Figure``,
not pyplot): no global figure state, nothing to close, rendering through Agg on a headless machine.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wisardq.errors import UsageError

DPI = 110


def check_figure_file(option: str, path: Path) -> None:
    """Refuse, before any work, a figure file matplotlib cannot write: an unknown extension or a missing folder."""
    kinds = Figure().canvas.get_supported_filetypes()
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in kinds:
        names = ", ".join(f".{k}" for k in sorted(kinds))
        raise UsageError(f"{option} {path}: expected a file name ending in one of {names} "
                         f"(got {'.' + suffix if suffix else 'no extension'})")  # fmt: skip
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise UsageError(f"{option} {path}: no such folder {parent}")
    if path.is_dir():
        raise UsageError(f"{option} {path}: is a folder, expected a file name")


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


def score_histograms(
    path: Path, series: Sequence[tuple[str, np.ndarray, int, int]], title: str
) -> Figure:
    """Share of learn steps per winning score r (RAMs), one panel per (label, shares, W_min, W_max).

    The learning window is drawn on each: r <= W_min creates, W_min < r < W_max trains, r >= W_max
    is recognised (seed paper, Figures 5 and 6); a legend says which colour is which. Returns the figure.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig = Figure(figsize=(3.2 * len(series), 3.9), dpi=DPI)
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
    handles = [Patch(color="tab:red", label="r <= W_min: a new state"),
               Patch(color="tab:orange", label="W_min < r < W_max: trained"),
               Patch(color="tab:green", label="r >= W_max: recognised"),
               Line2D([], [], color="k", lw=0.8, ls="--", label="the window W_min, W_max")]  # fmt: skip
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    fig.savefig(path, format="png")
    return fig
