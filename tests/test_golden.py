"""Golden numbers: a handful of the committed report's numbers recomputed straight from the
committed ``reports/runs/**/returns.csv`` and params files with pandas and scipy alone (none
of the report's functions), and found in ``reports/report.html`` as printed: two table
cells, two claims and the summary's ratio range."""

import html
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats

REPO = Path(__file__).resolve().parents[1]
RUNS = REPO / "reports/runs"
BEST = {"CartPole-v1": 500.0, "Acrobot-v1": 0.0}  # the best return of an episode


@pytest.fixture(scope="module")
def text() -> str:
    """The committed report's text, tags dropped, entities and spaces normalised."""
    raw = (REPO / "reports/report.html").read_text()
    return re.sub(r"\s+", " ", html.unescape(re.sub(r"<[^>]+>", " ", raw)))


def regrets(run: str, env: str) -> np.ndarray:
    """Per-seed regret [S]: the sum over episodes of (best return − the episode's return)."""
    df = pd.read_csv(RUNS / run / "returns.csv")
    return (BEST[env] - df["return"]).groupby(df["seed"]).sum().to_numpy()


def k(x: float) -> str:
    """As the report prints regret: thousands, one decimal, a true minus sign."""
    return f"{x / 1000:,.1f}k".replace("-", "−")


def t_ci(x: np.ndarray) -> tuple[float, float]:
    half = stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size)
    return x.mean() - half, x.mean() + half


@pytest.mark.parametrize("run, env", [("dqn/cartpole/type1-softmax-t1-lr1e-4", "CartPole-v1"),
                                      ("reinforce/acrobot/baseline-h32-lr1e-2-clr1e-2",
                                       "Acrobot-v1")])
def test_a_table_cell(text, run, env):
    """Tables 1-8: 'mean ± std [95% interval]' of a row's per-seed regret."""
    r = regrets(run, env)
    low, high = t_ci(r)
    assert f"{k(r.mean())} ± {k(r.std(ddof=1))} [{k(low)}, {k(high)}]" in text


def test_a_claim_on_two_groups(text):
    """'The baseline variant has lower regret (Figure 5)': both means and Welch's interval of
    their difference over the 20-seed runs."""
    a = regrets("reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3", "CartPole-v1")
    b = regrets("reinforce/cartpole/fig5-nobaseline-h32-lr5e-3", "CartPole-v1")
    assert f"with baseline {k(a.mean())} vs without baseline {k(b.mean())} mean regret" in text
    ci = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert f"{k(a.mean() - b.mean())} [{k(ci.low)}, {k(ci.high)}]" in text


def test_a_claim_on_final_returns(text):
    """'Both types converge to about 250 (Figure 2)': type 1's mean last-100 return with its
    t interval over seeds."""
    df = pd.read_csv(RUNS / "dqn/cartpole/type1-softmax-t1-lr1e-4/returns.csv")
    last = df[df["episode"] >= df["episode"].max() - 99].groupby("seed")["return"].mean()
    low, high = t_ci(last.to_numpy())
    assert f"type 1 {last.mean():.1f} [{low:.1f}, {high:.1f}]" in text


def test_the_summarys_ratio_range(text):
    """Dueling DQN's corrected regret over the published value, lowest and highest row."""
    ratios = []
    for path in sorted((REPO / "params/dqn").glob("*/*.yaml")):
        p = yaml.safe_load(path.read_text())
        if "table" in p and "published_regret" in p:
            run = path.relative_to(REPO / "params").with_suffix("")
            ratios.append(regrets(str(run), p["env"]).mean() / p["published_regret"])
    assert len(ratios) == 14
    assert f"{min(ratios):.2f}–{max(ratios):.2f}×" in text
