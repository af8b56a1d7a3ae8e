"""How the harness prints a figure: one rule for every table and paragraph it generates."""

from __future__ import annotations


def fmt(v: float) -> str:
    """How every figure is printed: thousands with commas, then 1 decimal from 10, 3 digits below."""
    if abs(v) >= 1000:
        return f"{v:,.0f}"
    if abs(v) >= 10:
        return f"{v:.1f}"
    return f"{v:.3g}"


def ratio(v: float) -> str:
    return f"{v:,.0f}x" if v >= 100 else f"{v:.2f}x"
