"""Plots: learning curves with a band, equations as PNG."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from rlstudy.plots import plot_learning_curves, render_math  # noqa: E402


def _returns(level: float) -> pd.DataFrame:
    rows = [(s, e, level + s + e) for s in range(3) for e in range(5)]
    return pd.DataFrame(rows, columns=["seed", "episode", "return"])


def test_plot_learning_curves_one_line_and_band_per_label():
    ax = plot_learning_curves({"a": _returns(0.0), "b": _returns(10.0)}, optimal=20.0)
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
    assert len(lines) == 2
    # the mean of seeds 0, 1, 2 at episode e is level + 1 + e
    assert list(lines[0].get_ydata()) == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert len(ax.collections) >= 2  # the ±1 std bands
    assert "3 seeds" in ax.get_legend().get_texts()[0].get_text()
    plt.close("all")


def test_render_math_is_png():
    png = render_math(r"Q(s,a) = V(s) + A(s,a) - \max_{a'} A(s,a')")
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 500
