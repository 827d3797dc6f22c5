"""Number formats, one per quantity, and intervals as text.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rlstudy.stats import Interval


__all__ = ["fmt_value", "fmt_pm", "fmt_number", "interval_text", "bounds_text"]


def fmt_value(x: Any) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "–"
    if isinstance(x, (int, np.integer)):
        return f"{x:d}"
    x = float(x)
    if x != 0 and (abs(x) < 1e-2 or abs(x) >= 1e5):
        return f"{x:.2e}".replace("e-0", "e-").replace("e+0", "e")
    return f"{x:g}"


def fmt_pm(m: float, s: float, digits: int = 1) -> str:
    return f"{m:,.{digits}f} ± {s:,.{digits}f}"


def fmt_number(x: float) -> str:
    """Numbers as the report prints them: thousands separators, 1 decimal (3 if small)."""
    if x is None or not np.isfinite(x):
        return "n/a"
    return f"{x:,.1f}" if abs(x) >= 10 else f"{x:,.3g}"


def interval_text(ci: Interval, fmt: Any = None) -> str:
    """'12.3 [10.1, 14.2]' with the report's number format."""
    return ci.format(fmt or fmt_number)


def bounds_text(ci: Interval) -> str:
    """'[10.1, 14.2]': the interval alone."""
    return f"[{fmt_number(ci.low)}, {fmt_number(ci.high)}]"
