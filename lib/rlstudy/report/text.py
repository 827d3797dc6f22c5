"""Number formats, one per quantity, and intervals as text.

Regret is printed in thousands with one decimal ("160.2k"), regret per episode and returns
with one decimal, learning rates as "1e-3", episodes as whole numbers, minutes with one
decimal, probabilities and p-values with two digits; a negative number takes the minus
sign (−), not a hyphen. Every table and sentence of the report formats through here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from rlstudy.stats import Interval

__all__ = ["number_word", "fmt_share_of",
           "fmt_pm", "fmt_number", "fmt_regret", "fmt_return", "fmt_lr", "fmt_minutes", "fmt_bar",
           "fmt_p", "fmt_prob", "fmt_pct", "fmt_episodes", "fmt_count", "interval_text",
           "bounds_text", "minus", "and_list"]

Fmt = Callable[[float], str]


def _finite(x: Any) -> bool:
    return x is not None and isinstance(x, (int, float, np.integer, np.floating)) and \
        math.isfinite(float(x))


def minus(text: str) -> str:
    """A formatted number's leading hyphen-minus written as the minus sign: -1.5 -> −1.5
    (an exponent keeps its hyphen: 1e-05)."""
    return "\u2212" + text[1:] if text.startswith("-") else text


def fmt_lr(x: Any) -> str:
    """A learning rate: 1e-3, 5e-3, 0.01 -> 1e-2, 2.5e-4 (two significant digits at most)."""
    if not _finite(x):
        return "–"
    mant, exp = f"{float(x):.1e}".split("e")
    return f"{mant.rstrip('0').rstrip('.')}e{int(exp)}"


def fmt_regret(x: Any) -> str:
    """Regret (and differences of regret) in thousands: 160.2k."""
    return minus(f"{float(x) / 1000:,.1f}k") if _finite(x) else "–"


def fmt_return(x: Any, signed: bool = False) -> str:
    """A return or regret per episode: one decimal (``signed``: with its sign, +1.5)."""
    return minus(f"{float(x):{'+' if signed else ''},.1f}") if _finite(x) else "–"


def fmt_minutes(seconds: Any) -> str:
    """A duration in minutes, one decimal: 62.2."""
    return f"{float(seconds) / 60:,.1f}" if _finite(seconds) else "–"


def fmt_bar(x: Any) -> str:
    """A return bar or target, as short as it is exact: −100, 475, 250."""
    return minus(f"{float(x):g}") if _finite(x) else "–"


def fmt_number(x: Any) -> str:
    """A plain measured number: thousands separators, one decimal (three digits if small)."""
    if not _finite(x):
        return "–"
    x = float(x)
    return minus(f"{x:,.1f}" if abs(x) >= 10 else f"{x:,.3g}")


def fmt_episodes(x: Any) -> str:
    """An episode count or index."""
    return minus(f"{float(x):,.0f}") if _finite(x) else "–"


def fmt_count(n: int, noun: str) -> str:
    """A count with its noun: '1 run', '18 runs'."""
    return f"{n:,} {noun}{'' if n == 1 else 's'}"


def number_word(n: int) -> str:
    """'Three' for a count that starts a sentence (one to ten), else its digits."""
    words = ("Zero", "One", "Two", "Three", "Four", "Five", "Six", "Seven", "Eight", "Nine",
             "Ten")
    return words[n] if 0 <= n < len(words) else f"{n:,}"


def and_list(items: Iterable[str]) -> str:
    """'a', 'a and b', 'a, b and c'."""
    items = list(items)
    return " and ".join([", ".join(items[:-1]), items[-1]] if len(items) > 2 else items)


def fmt_p(p: Any) -> str:
    """A p-value with two significant digits, zeros kept: 0.50, 0.049, 0.0094, <0.001; '–'
    when there is none."""
    if not _finite(p):
        return "–"
    return "<0.001" if float(p) < 0.001 else f"{float(p):#.2g}"


def fmt_prob(x: Any) -> str:
    """A probability: 0.85."""
    return f"{float(x):.2f}" if _finite(x) else "–"


def fmt_pct(x: Any) -> str:
    """A fraction as a signed percentage: +12%."""
    return minus(f"{float(x) * 100:+.0f}%") if _finite(x) else "–"


def fmt_pm(m: float, s: float, fmt: Fmt = fmt_regret) -> str:
    """'mean ± std' in one format."""
    return f"{fmt(m)} ± {fmt(s)}"


def interval_text(ci: Interval | None, fmt: Fmt = fmt_number) -> str:
    """'12.3 [10.1, 14.2]' in one format; an unbounded side prints as ∞."""
    if ci is None:
        return "–"
    side = lambda v: fmt(v) if _finite(v) else ("−∞" if v < 0 else "∞")  # noqa: E731
    return f"{side(ci.estimate)} [{side(ci.low)}, {side(ci.high)}]"


def bounds_text(ci: Interval, fmt: Fmt = fmt_number) -> str:
    """'[10.1, 14.2]': the interval alone."""
    return interval_text(ci, fmt).split(" ", 1)[1]


def fmt_share_of(k: int, n: int, ci: Interval) -> str:
    """'5 of 20 (9–49%)': a count of n with the 95% interval of its fraction, in percent."""
    return f"{k} of {n} ({100 * ci.low:.0f}–{100 * ci.high:.0f}%)"
