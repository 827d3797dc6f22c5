"""rlstudy.ablations: the specs point at real params files, and each generated sentence
follows the data (opposite data, opposite answer)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rlstudy.config import load_config
from rlstudy.report import ablations as A
from rlstudy.report.original import seed_episodes

PARAMS = Path(__file__).resolve().parents[1] / "params"
OPTIMAL = {"CartPole-v1": 500.0, "Acrobot-v1": 0.0}


class FakeStore:
    """What the ablations read of a RunStore, from return matrices [S, E] per run id."""

    def __init__(self, mats: dict[str, tuple[str, np.ndarray]],
                 published: dict[str, float] | None = None) -> None:
        self._m = {k: m for k, (_, m) in mats.items()}
        self._env = {k: env for k, (env, _) in mats.items()}
        self.returns = {k: pd.DataFrame([(s, e, float(m[s, e])) for s in range(m.shape[0])
                                         for e in range(m.shape[1])],
                                        columns=["seed", "episode", "return"])
                        for k, (_, m) in mats.items()}
        regrets = [(OPTIMAL[env] - m).sum(axis=1) for env, m in mats.values()]
        rows = {k: load_config(PARAMS / f"{k}.yaml") if (published or {}).get(k) else None
                for k in mats}
        self.runs = pd.DataFrame({"seed_regrets": regrets,
                                  "published_regret": [(published or {}).get(k) for k in mats],
                                  "episodes": [m.shape[1] for _, m in mats.values()],
                                  "table": [c.table if c else None for c in rows.values()],
                                  "row": [c.row if c else None for c in rows.values()]},
                                 index=list(mats))
        self.evaluation: dict[str, pd.DataFrame] = {}

    def matrix(self, run: str) -> np.ndarray:
        return self._m[run]

    def derived(self, key: str, compute):  # no cache: the tests change the runs in place
        return compute(self)

    def config(self, run: str) -> dict:
        return {"env": self._env[run], "optimal_return": OPTIMAL[self._env[run]],
                "max_steps": 500}

    def seed_regrets(self, run: str, episodes: int | None = None) -> np.ndarray:
        if episodes is None:
            return np.asarray(self.runs.loc[run, "seed_regrets"], np.float64)
        env = self._env[run]
        return (OPTIMAL[env] - self._m[run][:, :episodes]).sum(axis=1)


def flat(level: float, noise: float = 1.0, seeds: int = 6, episodes: int = 120,
         seed: int = 0) -> np.ndarray:
    """[seeds, episodes] returns at ``level`` with Gaussian noise (seeded: order-free)."""
    return level + noise * np.random.default_rng(seed).standard_normal((seeds, episodes))


def ablation(key: str) -> A.Ablation:
    return next(a for a in A.ABLATIONS if a.key == key)


def store_for(ab: A.Ablation, levels: dict[str, float], noise: dict[str, float] | None = None,
              drop: str | None = None, seeds: int = 6) -> FakeStore:
    """Every run of ``ab`` flat at levels[label] (by variant label), both envs alike."""
    mats, published = {}, {}
    for g in ab.groups:
        shift = 0.0 if g.env == "CartPole-v1" else -500.0
        for k, v in enumerate(g.variants):
            if v.run != drop:
                mats[v.run] = (g.env, flat(levels[v.label] + shift,
                                           (noise or {}).get(v.label, 1.0), seeds, seed=k))
        if g.published_row:  # the seed's row: 5 of the default's seeds, the seed's regret
            mats[g.published_row] = (g.env, mats[g.variants[0].run][1][:5])
            cfg = load_config(PARAMS / f"{g.published_row}.yaml")  # the original's episodes
            published[g.published_row] = levels.get("published", 0.0) * seed_episodes(
                cfg.table, cfg.row)
    return FakeStore(mats, published)


def test_every_run_of_an_ablation_has_its_params_file():
    for ab in A.ABLATIONS:
        titles = [g.title for g in ab.groups]
        assert titles and len(set(titles)) == len(titles)  # each group named apart
        for g in ab.groups:
            assert not g.variants[0].run.startswith("ablations/")  # the default: a main run
            assert any(v.run.startswith(f"ablations/{ab.key}/") for v in g.variants)
            for v in g.variants:
                # a replica run reads its row's params file (the variant sets the defects)
                params = v.run.removeprefix("replica/")
                assert v.single == (params == v.run)
                assert load_config(PARAMS / f"{params}.yaml").env == g.env


@pytest.mark.parametrize("flip", [False, True])
def test_type_sentence_says_whether_the_head_changes_the_answer(flip):
    ab = ablation("aggregation-scope")
    # per state: type 1 clearly lower regret (higher return); batch-wide: as per state, or flipped
    levels = {"type 1, per state": 400, "type 2, per state": 300,
              "type 1, batch-wide": 300 if flip else 400,
              "type 2, batch-wide": 400 if flip else 300}
    sentences = A.ablation_sentences(store_for(ab, levels), ab)
    assert len(sentences) == 2
    for s in sentences:
        assert ("reverses the answer" in s) is flip and ("does not change" in s) is (not flip)
        assert "per state (type 1 lower)" in s
        assert ("batch-wide head (type 2 lower)" in s) is flip


def test_type_sentence_hedges_when_one_head_cannot_decide():
    ab = ablation("aggregation-scope")
    levels = {"type 1, per state": 400, "type 2, per state": 300,
              "type 1, batch-wide": 350, "type 2, batch-wide": 350}
    store = store_for(ab, levels)
    for g in ab.groups:  # batch-wide: equal means, seeds spread far apart -> undecided
        for v, sign in ((g.variants[2], 1.0), (g.variants[3], -1.0)):
            m = store._m[v.run]
            m = m.mean() + sign * 100.0 * np.linspace(-1, 1, m.shape[0])[:, None] + 0 * m
            store._m[v.run] = m
            store.runs.at[v.run, "seed_regrets"] = (OPTIMAL[store._env[v.run]] - m).sum(axis=1)
    for s in A.ablation_sentences(store, ab):
        assert "batch-wide head (inconclusive)" in s and "may change the answer" in s


def test_variance_sentence_follows_the_spread():
    ab = ablation("critic")
    levels = {"trained critic": 450, "frozen critic (half of defect 4)": 450, "no baseline": 450}

    def spread(frozen: float) -> list[str]:
        # then give each seed its own level: a spread of regrets (Brown–Forsythe: 10+ seeds)
        mats = store_for(ab, levels, seeds=12)
        for run, m in list(mats._m.items()):
            label = next(v.label for g in ab.groups for v in g.variants if v.run == run) \
                if any(v.run == run for g in ab.groups for v in g.variants) else None
            width = {"trained critic": 1.0, "frozen critic (half of defect 4)": frozen,
                     "no baseline": 60.0}.get(label, 1.0)
            m = m + width * np.linspace(-1, 1, m.shape[0])[:, None]
            mats._m[run] = m
            mats.runs.at[run, "seed_regrets"] = (OPTIMAL[mats._env[run]] - m).sum(axis=1)
        return A.ablation_sentences(mats, ab)

    quiet = spread(60.0)
    assert all("trained critic / none" in s and ": lower)" in s for s in quiet)
    assert all("answers otherwise than the trained one" in s for s in quiet)
    same = spread(1.0)
    assert all("answers as the trained one does" in s for s in same)


def test_gap_sentence_finds_the_variant_at_the_published_regret():
    ab = ablation("reinforce-choices")
    # the published regret per episode is 290: CartPole at return 210 matches it
    levels = {"TD(0) critic, standardised": 300, "TD(0) critic, raw": 250,
              "Monte-Carlo critic, standardised": 210, "Monte-Carlo critic, raw": 200,
              "published": 290}
    s = A.ablation_sentences(store_for(ab, levels), ab)[0]
    assert ("published 290.0 per episode lies inside the interval of Monte-Carlo critic, "
            "standardised") in s
    levels["Monte-Carlo critic, standardised"] = 350  # far from the published value
    s = A.ablation_sentences(store_for(ab, levels), ab)[0]
    assert "no variant's interval holds" in s


def test_solved_sentence_and_missing_runs():
    ab = ablation("target-sync")
    levels = {"every 20 gradient steps": 480, "every update of every 20th episode": 100}
    s = A.ablation_sentences(store_for(ab, levels), ab)
    assert "changes whether" in s[0] and "not solved with it, solved without" in s[0]
    assert "(worse)" in s[0]
    gone = ab.groups[0].variants[1].run
    s = A.ablation_sentences(store_for(ab, levels, drop=gone), ab)
    assert s[0].startswith("CartPole-v1: cannot be decided yet")


def test_table_and_figure():
    ab = ablation("aggregation-scope")
    store = store_for(ab, {"type 1, per state": 400, "type 2, per state": 300,
                           "type 1, batch-wide": 300, "type 2, batch-wide": 400})
    t = A.ablation_table(store, ab)
    assert len(t) == 8 and t.shape[1] <= 7
    assert t["Effect [95% CI]"].tolist()[:2] == ["reference", "reference"]
    assert "vs type 1, per state: worse" in t["Effect [95% CI]"].tolist()[2]
    assert "vs type 2, per state: better" in t["Effect [95% CI]"].tolist()[3]
    gone = A.ablation_table(store_for(ab, {"type 1, per state": 400, "type 2, per state": 300,
                                           "type 1, batch-wide": 300, "type 2, batch-wide": 400},
                                      drop=ab.groups[0].variants[0].run), ab)
    assert gone["Regret [95% CI]"].tolist()[0] == "not run yet"
    assert gone["Effect [95% CI]"].tolist()[2] == "its reference is not run yet"
    fig, caption = A.ablation_figure(store, ab, 10)
    assert len(fig.axes) == 2 and caption.startswith("Figure 10: ") and "95% interval" in caption
    import matplotlib.pyplot as plt

    plt.close(fig)
    effects = A.ablation_effects(store)
    assert set(effects["direction"]) <= set(A.DIRECTIONS.values()) and len(effects) == 4
    assert set(effects["holm_direction"]) <= set(A.DIRECTIONS.values())


def test_one_seed_decides_nothing():
    ab = ablation("aggregation-scope")
    store = store_for(ab, {"type 1, per state": 400, "type 2, per state": 300,
                           "type 1, batch-wide": 300, "type 2, batch-wide": 400})
    store._m = {k: m[:1] for k, m in store._m.items()}  # keep one seed of every run
    store.runs["seed_regrets"] = [np.asarray(r)[:1] for r in store.runs["seed_regrets"]]
    s = A.ablation_sentences(store, ab)[0]
    assert "type 1 lower" not in s and s.count("(inconclusive)") == 2


def test_a_change_within_ten_percent_is_negligible_and_a_stuck_seed_makes_a_mixture():
    """The claims' rule decides the ablations too: TOST at ±10% shows a negligible change;
    a seed that never learns (every episode at the worst return) makes the comparison a
    permutation test's."""
    ab = ablation("target-sync")
    levels = {"every 20 gradient steps": 400, "every update of every 20th episode": 400}
    store = store_for(ab, levels, seeds=12)
    eff = A.ablation_effects(store)
    assert set(eff["direction"]) == {"negligible"}
    run = ab.groups[0].variants[1].run
    store._m[run] = store._m[run].copy()
    store._m[run][0] = 0.0  # seed 0 never learns (CartPole-v1's worst return)
    eff = A.ablation_effects(store)
    c = A._compare(store, ab.groups[0].variants[1], ab.groups[0].variants[0])
    assert c.result.test.startswith("permutation")
    assert eff.loc[eff["run"] == run, "direction"].iloc[0] != "negligible"


def test_a_variant_an_earlier_table_compares_is_named_not_repeated():
    """T3.3's batch-wide and by-episode runs are the aggregation and target-sync ablations'
    Acrobot variants: the one-defect-at-a-time table names those tables instead."""
    from rlstudy.report.numbering import REPORT

    ab = ablation("dqn-defects")
    labels = {v.label: 400.0 for g in ab.groups for v in g.variants}
    t = A.ablation_table(store_for(ab, labels), ab)
    t33 = t[t["Environment"] == "Acrobot-v1, T3.3"]
    t33 = dict(zip(t33["Variant"].str.split("\n").str[0], t33["Regret [95% CI]"]))
    assert t33["batch-wide aggregation"] == f"as in {REPORT.ref('ablation:aggregation-scope')}"
    assert t33["target sync by episode"] == f"as in {REPORT.ref('ablation:target-sync')}"
    assert not t33["corrected"].startswith("as in")  # a reference stays: it is compared with
    assert not t33["time limit as termination"].startswith("as in")
    t13 = t[t["Environment"] == "CartPole-v1, T1.3"]["Regret [95% CI]"]
    assert not any(x.startswith("as in") for x in t13)


def test_each_pair_is_compared_once_and_the_table_sentences_and_forest_read_it(monkeypatch):
    """comparisons() holds every pair an ablation compares (each variant against its
    reference; type 1 against type 2 with each head): the table, the sentences and the
    forest's frame all read it, so each pair's test runs once per store."""
    ab = ablation("aggregation-scope")
    store = store_for(ab, {"type 1, per state": 400, "type 2, per state": 300,
                           "type 1, batch-wide": 300, "type 2, batch-wide": 400})
    cache: dict = {}
    store.derived = lambda key, compute: (cache[key] if key in cache  # type: ignore[method-assign]
                                          else cache.setdefault(key, compute(store)))
    calls, real = [], A._compare
    monkeypatch.setattr(A, "_compare",
                        lambda s, v, r: calls.append((v.run, r.run)) or real(s, v, r))
    A.ablation_table(store, ab)
    A.ablation_sentences(store, ab)
    effects = A.ablation_effects(store)
    wanted = {(v.run, ref.run) for g in ab.groups for v in g.variants
              if (ref := A.reference(g, v)) is not None}
    wanted |= {(g.variants[i].run, g.variants[i + 1].run) for g in ab.groups for i in (0, 2)}
    assert len(calls) == len(set(calls)) and wanted <= set(calls) == set(A.comparisons(store))
    for (run, ref), c in A.comparisons(store).items():  # the Welch difference of the seeds
        diff = store.seed_regrets(run).mean() - store.seed_regrets(ref).mean()
        assert c.diff.estimate == pytest.approx(diff) and c.mean_b == pytest.approx(
            store.seed_regrets(ref).mean())
    for _, e in effects.iterrows():
        c = A.comparisons(store)[(e["run"], e["reference"])]
        assert e["effect"].estimate == pytest.approx(c.diff.estimate / abs(c.mean_b))


def _cached(store: FakeStore) -> FakeStore:
    """``store`` with a derived-facts cache, as a RunStore has."""
    cache: dict = {}
    store.derived = lambda key, compute: (cache[key] if key in cache  # type: ignore[method-assign]
                                          else cache.setdefault(key, compute(store)))
    return store


def test_a_runs_numbers_are_its_intervals_its_final_return_and_its_solved_verdict():
    """run_numbers(): the table's and the sentences' per-run numbers, counted here from the
    returns: regret and regret per episode with t intervals, the last-100 mean and the
    greedy mean; run_solved(): the claims' "solved" rule (CartPole-v1's bar 195); each once
    per store and run."""
    from rlstudy.report.solved import greedy_means
    from rlstudy.stats import t_interval

    ab = ablation("target-sync")
    store = _cached(store_for(ab, {"every 20 gradient steps": 480,
                                   "every update of every 20th episode": 100}))
    good, bad = (v.run for v in ab.groups[0].variants)
    store.evaluation[good] = pd.DataFrame({"seed": [0, 0, 1, 1, 2, 2],
                                           "return": [490.0, 492.0, 470.0, 470.0, 500.0, 496.0]})
    n = A.run_numbers(store, good)
    assert n is A.run_numbers(store, good)
    regrets = (500.0 - store.matrix(good)).sum(axis=1)
    assert n.seeds == 6 and n.regret == t_interval(regrets)
    assert n.per_episode == t_interval(regrets / 120)
    assert n.final == pytest.approx(store.matrix(good)[:, -100:].mean())
    assert n.greedy == t_interval(greedy_means(store, good))
    assert n.greedy.estimate == pytest.approx((491 + 470 + 498) / 3)  # per-seed means first
    assert (A.run_solved(store, good), A.run_solved(store, bad)) == ("confirmed", "refuted")
    assert A.run_solved(store, good) is A.run_solved(store, good)
    assert A.run_numbers(store, bad).greedy is None  # no evaluation


def test_a_groups_spreads_follow_the_seeds_widths():
    """spreads(): Brown–Forsythe of each critic's per-seed regret against no baseline's."""
    ab = ablation("critic")
    g = ab.groups[0]

    def widths(frozen: float) -> A.Spreads:
        store = _cached(store_for(ab, {v.label: 450 for v in g.variants}, seeds=12))
        for v, w in zip(g.variants, (1.0, frozen, 60.0)):
            m = store._m[v.run] + w * np.linspace(-1, 1, 12)[:, None]
            store._m[v.run] = m
            store.runs.at[v.run, "seed_regrets"] = (OPTIMAL[g.env] - m).sum(axis=1)
        f = A.spreads(store, g)
        assert f is A.spreads(store, g)
        return f

    quiet, wide = widths(1.0), widths(60.0)
    assert quiet.trained.outcome == quiet.frozen.outcome == "confirmed"
    assert wide.trained.outcome == "confirmed" and wide.frozen.outcome != "confirmed"


def test_a_groups_gap_names_the_variants_at_the_published_regret_and_the_closest():
    ab = ablation("reinforce-choices")
    g = ab.groups[0]  # CartPole-v1: regret per episode 500 - level
    levels = {"TD(0) critic, standardised": 300, "TD(0) critic, raw": 250,
              "Monte-Carlo critic, standardised": 210, "Monte-Carlo critic, raw": 200,
              "published": 290}
    f = A.gap(_cached(store_for(ab, levels)), g)
    assert f is not None and f.published == pytest.approx(290.0)
    assert f.inside == ("Monte-Carlo critic, standardised",)
    assert f.closest == "Monte-Carlo critic, standardised" and f.closest_ci.low <= 290.0
    levels["Monte-Carlo critic, standardised"] = 350  # per episode 150: now 300 is closest
    f = A.gap(_cached(store_for(ab, levels)), g)
    assert f is not None and f.inside == () and f.closest == "Monte-Carlo critic, raw"
    assert f.closest_ci.estimate == pytest.approx(300.0, abs=1.0)
    store = store_for(ab, levels)
    store.runs = store.runs.drop(index=g.published_row)
    del store.returns[g.published_row]
    assert A.gap(store, g) is None  # no published row to compare with
