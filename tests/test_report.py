"""Report: runs -> tables, figures, claims; and the smoke report built end to end."""

import json
import os
import re
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

import pandas as pd
import pytest
import scipy.stats

from rlstudy import layout
from rlstudy import report as R
from rlstudy.layout import relative_path
from rlstudy.metrics import regret
from rlstudy.report import ablations as A

sys.path.insert(0, str(Path(__file__).parent))
from report_fixtures import (  # noqa: E402
    ROWS,
    extra_run_ids,
    write_all_runs,
    write_extra_runs,
    write_replica_runs,
    write_run,
)

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def runs_root(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("runs") / "runs"
    return write_replica_runs(write_extra_runs(write_all_runs(root)))


@pytest.fixture(scope="module")
def store(runs_root) -> R.RunStore:
    return R.load_runs(runs_root)


def test_profile_layout():
    assert (layout.runs_root("full"), layout.profile_root("full")) == (Path("reports/runs"),
                                                                       Path("reports"))
    assert (layout.runs_root("smoke"), layout.profile_root("smoke")) == (
        Path("reports/profiles/smoke/runs"), Path("reports/profiles/smoke"))


def test_every_table_row_and_figure_found(store):
    n_rows = len(ROWS) - 2  # Figure 4's runs have no table
    assert store.runs.loc[store.runs["series"].isna(), "table"].notna().sum() == n_rows
    replica = store.runs["series"] == "replica"
    assert store.runs.loc[replica, "table"].notna().sum() == n_rows
    assert not store.skipped and len(store.runs) == len(ROWS) + len(extra_run_ids()) + n_rows
    for t, spec in R.SEED_TABLES.items():
        rows = R.table_rows(store, t)
        assert list(rows["row"]) == list(range(1, spec.n_rows + 1))
        assert list(R.table_rows(store, t, "replica")["run_id"]) == [
            f"replica/{r}" for r in rows["run_id"]]
        shown = R.format_table(store, t)
        assert {"Published", "Ours: regret\n[95% CI]", "Replica: regret\n[95% CI]"} <= set(
            shown.columns) and len(shown) == spec.n_rows
        assert shown.shape[1] <= 8
    for f in R.SEED_FIGURES:
        assert len(R.figure_curves(store, f)) == 2
    assert R.figure_runs(store, 4)["n_seeds"].tolist() == [10, 10]
    assert R.missing_runs(store).empty


def test_regret_numbers_come_from_the_returns(store):
    rid = "dqn/cartpole/type1_row1"
    by_hand = (500.0 - store.returns[rid]["return"]).groupby(store.returns[rid]["seed"]).sum()
    row = R.table_rows(store, 1).iloc[0]
    assert row["regret_mean"] == pytest.approx(by_hand.mean())
    assert row["regret_std"] == pytest.approx(by_hand.std(ddof=1))
    assert row["regret_per_episode_mean"] == pytest.approx(by_hand.mean() / 60)
    # the seed's regret over the seed's budget (500 episodes), whatever ours was
    assert row["published_per_episode"] == pytest.approx(160185.8 / 500)
    assert R.seed_episodes(6, 5) == 500 and R.seed_episodes(6, 4) == 1000


def test_missing_runs_are_listed(tmp_path, runs_root):
    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    shutil.rmtree(root / "dqn/cartpole/type2_row1")
    params = tmp_path / "params"
    (params / "dqn/cartpole").mkdir(parents=True)
    (params / "dqn/cartpole/type2_row1.yaml").write_text("algorithm: dqn\n")
    (params / "dqn/cartpole/type1_row1.yaml").write_text("algorithm: dqn\n")
    store = R.load_runs(root)
    missing = R.missing_runs(store, params)
    assert set(missing["what"]) == {"Table 2, row 1", "Figure 2",
                                    "params/dqn/cartpole/type2_row1.yaml"}
    claims = R.check_claims(store)
    assert any(c.verdict == "inconclusive" and "Figure 2" in c.sentence for c in claims)
    assert "3 items missing" in R.missing_html(missing)


def test_figure_falls_back_to_the_seed_rows(tmp_path):
    for name, agg, table in [("a", "mean", 1), ("b", "max", 2)]:
        write_run(tmp_path / "dqn/cartpole" / name,
                  dict(algorithm="dqn", env="CartPole-v1", aggregation=agg, episodes=20,
                       table=table, row=1))
    store = R.load_runs(tmp_path)
    assert [k.split(",")[0] for k in R.figure_curves(store, 2)] == ["type 1 (mean)",
                                                                     "type 2 (max)"]


def _fig2_claim(tmp_path: Path, type1_speed: float, type2_speed: float, noise: float = 0.02,
                seeds: int = 5):
    for name, agg, table, speed in [("t1", "mean", 1, type1_speed), ("t2", "max", 2, type2_speed)]:
        write_run(tmp_path / "dqn/cartpole" / name,
                  dict(algorithm="dqn", env="CartPole-v1", aggregation=agg, episodes=200,
                       table=table, row=1, figure=2, seeds=list(range(seeds))),
                  speed=speed, noise=noise, seed=1)
    store = R.load_runs(tmp_path)
    claims = [c for c in R.check_claims(store) if c.text.startswith("Type 1 has lower regret")
              and "Figure 2" in c.text]
    return store, claims[0]


def test_claim_verdict_follows_the_data(tmp_path):
    """Opposite data, opposite verdicts; equal data with few seeds: inconclusive."""
    store, good = _fig2_claim(tmp_path / "a", 2.0, 1.0)
    _, bad = _fig2_claim(tmp_path / "b", 1.0, 2.0)
    _, same = _fig2_claim(tmp_path / "c", 1.0, 1.0, noise=0.3, seeds=2)
    assert (good.verdict, bad.verdict, same.verdict) == ("confirmed", "refuted", "inconclusive")
    t1 = regret(store.returns["dqn/cartpole/t1"], 500.0).mean()
    assert f"{t1 / 1000:,.1f}k" in good.sentence and good.p_value < 0.05
    assert good.effect.estimate > 0 > bad.effect.estimate


def test_self_contained_html_drops_scripts_and_cdn_links():
    page = ('<html><head><script src="https://cdn.example/mathjax.js"></script>'
            '<link rel="stylesheet" href="https://cdn.example/x.css"><script>var a=1;</script>'
            '</head><body><a href="https://example.org">ok</a></body></html>')
    assert R.external_refs(page) == ["https://cdn.example/mathjax.js", "https://cdn.example/x.css"]
    clean = R.self_contained_html(page)
    assert "<script" not in clean and R.external_refs(clean) == []
    assert "@page" in clean


def pdf_pages(pdf: bytes) -> int:
    """Count /Type /Page objects, inflating compressed object streams (no PDF library)."""
    text = pdf
    for m in re.finditer(rb"stream\r?\n(.*?)endstream", pdf, re.S):
        try:
            text += zlib.decompress(m.group(1))
        except zlib.error:
            pass
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", text))


@pytest.mark.slow
def test_smoke_report_builds(tmp_path, runs_root):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "rlstudy", "report", "--profile", "smoke", "--runs-root",
           str(runs_root), "--out-dir", str(out), "--params-dir", ""]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    html = (out / "report.html").read_text()
    for t in range(1, 9):
        assert f"<b>Table {t}:</b>" in html
    for f in range(2, 7):
        assert f"<b>Figure {f}:</b>" in html
    assert "All runs are present" in html
    text = html.replace("&#x27;", "'")
    for heading in ("Summary", "1 Method", "6 Ours against the published values",
                    "7 The original's claims", "8 Greedy evaluation and seeds that never learn",
                    "9 What explains the original's numbers", "10 Ablations", "11 Other runs",
                    "12 Discussion and limitations", "13 Timing and provenance", "Appendix"):
        assert f">{heading}" in text, heading
    refs = R.report_numbering(others=len(R.other_runs_table(
        R.load_runs(runs_root), R.covered_runs(R.load_runs(runs_root)))))
    for i, ab in enumerate(A.ABLATIONS):
        assert f"10.{i + 1} {ab.title}" in text
        assert f"<b>{refs.ref('ablation:' + ab.key)}:</b>" in html
        assert f"<b>{refs.ref('ablation-figure:' + ab.key)}:</b>" in html
    for kind, first in (("Table", 9), ("Figure", 7)):  # ours, numbered in order of appearance
        seen = [int(n) for n in re.findall(rf"<b>{kind} (\d+):</b>", html) if int(n) >= first]
        assert list(dict.fromkeys(seen)) == refs.in_order(kind), kind
    assert "cannot be decided yet" not in html and "not run yet" not in html
    assert "<b>Figure 5b:</b>" in html and "with 8 seeds" in html
    assert "inconclusive" in html and "confirmed" in html
    assert len(re.findall(r'<img alt="Figure [^"]+" src="data:image/png;base64,', html)) >= 5 + 3
    assert "<script" not in html and R.external_refs(html) == []
    claims_csv, rows_csv = (out / "claims.csv").read_text(), (out / "rows.csv").read_text()
    assert claims_csv.splitlines()[0] == ",".join(R.findings.CLAIM_COLUMNS)
    assert rows_csv.splitlines()[0] == ",".join(R.findings.ROW_COLUMNS)
    assert len(rows_csv.splitlines()) == 1 + len(R.reproduction(R.load_runs(runs_root)))
    assert "Traceback" not in html
    assert 'data-mime-type="application/vnd.jupyter.stderr"' not in html  # no warnings
    pdf = (out / "report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and pdf_pages(pdf) >= 1
    nb = json.loads((out / "report.ipynb").read_text())
    assert nb["metadata"]["papermill"]["parameters"]["profile"] == "smoke"
    assert not list(out.glob(".tmp-*"))


def test_cli_registers_report():
    from rlstudy.cli import build_parser

    args = build_parser().parse_args(["report", "--profile", "smoke"])
    assert args.profile == "smoke" and callable(args.func)


def test_stray_and_broken_run_folders_are_left_out(tmp_path, runs_root):
    """A notebook's scratch run or a renamed params file's old folder must not take a table
    row; an unreadable folder must not stop the report."""
    import json
    import shutil

    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    real = root / "dqn/cartpole/type1_row1"
    stray = root / "scratch/dqn"
    shutil.copytree(real, stray)
    meta = json.loads((stray / "meta.json").read_text())
    meta["params_file"] = "params/dqn/cartpole/type1_row1.yaml"
    (stray / "meta.json").write_text(json.dumps(meta))
    broken = root / "dqn/cartpole/broken"
    broken.mkdir()
    (broken / "meta.json").write_text("{}")
    (broken / "returns.csv").write_text("seed,episode,return,length\n0,0,1.0,1\n")
    store = R.load_runs(root)
    assert "scratch/dqn" in store.skipped and "dqn/cartpole/broken" in store.skipped
    assert "scratch/dqn" not in store.runs.index
    assert R.table_rows(store, 1).iloc[0]["run_id"] == "dqn/cartpole/type1_row1"
    listed = R.missing_runs(store)["what"].tolist()
    assert "run folder scratch/dqn" in listed and "run folder dqn/cartpole/broken" in listed


def test_timing_table_times_derived_runs_by_their_source(store):
    t = R.timing_table(store).set_index("run")
    assert all(not str(v).startswith("from") for v in t["wall time (min)"])
    assert (t["env steps/s"].str.replace(",", "").astype(float) > 0).all()


def test_elapsed_spans_first_start_to_last_finish():
    metas = [{"finished_at": "2026-01-01T00:10:00+00:00", "wall_time_s": 600.0},  # 00:00-00:10
             {"finished_at": "2026-01-01T00:25:00+00:00", "wall_time_s": 300.0},  # 00:20-00:25
             {"finished_at": "2026-01-01T00:12:00+00:00", "wall_time_s": 0.0},  # derived run
             {"wall_time_s": 5.0}]  # no timestamp: left out
    assert R.elapsed_s(metas) == pytest.approx(25 * 60.0)
    assert R.elapsed_s([{"wall_time_s": 1.0}]) is None


def test_report_paths_are_shown_relative_to_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cwd = Path.cwd()
    assert relative_path(tmp_path / "reports/runs", cwd) == "reports/runs"
    outside = tmp_path.parent / "elsewhere"
    assert relative_path(outside, cwd) == str(outside.resolve())


def test_busy_time_leaves_out_the_pauses_between_runs():
    metas = [{"finished_at": "2026-01-01T00:10:00+00:00", "wall_time_s": 600.0},  # 00:00-00:10
             {"finished_at": "2026-01-01T00:08:00+00:00", "wall_time_s": 300.0},  # 00:03-00:08
             {"finished_at": "2026-01-01T00:25:00+00:00", "wall_time_s": 300.0},  # 00:20-00:25
             {"wall_time_s": 5.0}]  # no timestamp: left out
    assert R.busy_s(metas) == pytest.approx(15 * 60.0)
    assert R.elapsed_s(metas) == pytest.approx(25 * 60.0)
    assert R.busy_s([{"wall_time_s": 1.0}]) is None


def test_the_summary_gives_findings_in_at_most_ten_sentences(store):
    """Findings, not tallies: the replica, the corrected code per algorithm, the defects by
    name, the claims in their own words; one sentence per bullet."""
    matched = R.check_claims(store)
    sentences = R.summary_sentences(store, matched, R.check_claims(store, series=R.REPLICA))
    assert 5 <= len(sentences) <= 10
    for s in sentences:  # one sentence per bullet: no full stop before its end
        assert not re.search(r"[a-z0-9)]\. [A-Z]", s), s
    assert sentences[0].startswith("Run as the original's code ran")
    text = " ".join(sentences)
    for algo in ("Dueling DQN", "REINFORCE"):
        assert f"{algo}'s" in text
    said = [c for c in matched if c.verdict != "inconclusive"]
    from rlstudy.report.facts import claim_words

    assert said and all(f"“{claim_words(c.text)}”" in text for c in said)


def test_the_discussion_follows_where_the_published_values_sit(tmp_path, runs_root, store):
    """One sentence per algorithm and one for the claims; a replica that misses most rows
    says its code does not account for the published numbers; a defect is said to change
    regret after Holm's adjustment only where an adjusted comparison decides."""
    claims = R.check_claims(store)
    said = R.discussion(store, claims, R.check_claims(store, series=R.REPLICA))
    assert [s.split(":")[0] for s in said[:2]] == ["Dueling DQN", "REINFORCE"] and len(said) == 3
    rep, eff = R.reproduction(store), R.ablation_effects(store)
    for s, algo in zip(said, ("dqn", "reinforce")):
        part = rep[rep["algorithm"] == algo]
        held = int((part["replica_position"] == "within").sum())
        assert f"holds the published value on {held} of {len(part)} rows" in s
        assert ("does not account" in s) == (2 * held <= len(part))
        mine = eff[eff["single"].astype(bool) & eff["reference"].map(
            lambda r, algo=algo: store.runs.loc[r, "algorithm"] == algo).astype(bool)]
        assert ("after Holm's adjustment (" in s) == bool(
            (mine["holm_direction"] != "inconclusive").any())
    assert said[2].startswith("Of the ") and "turn" in said[2]


def test_the_discussion_and_summary_say_nothing_of_runs_that_are_not_there(tmp_path, runs_root):
    root = tmp_path / "runs"  # the study alone: no replica, no ablation
    shutil.copytree(runs_root, root, ignore=shutil.ignore_patterns("replica", "ablations"))
    store = R.load_runs(root)
    claims = R.check_claims(store)
    replica = R.check_claims(store, series=R.REPLICA)
    said = R.discussion(store, claims, replica)
    assert len(said) == 2  # no claims sentence: the replica checks none
    assert not any("replica" in s or "Figure 10" in s for s in said), said
    rep = R.reproduction(store)
    within = int((rep[rep["algorithm"] == "dqn"]["ours_position"] == "within").sum())
    assert said[0].startswith(f"Dueling DQN: our corrected code holds the published value on "
                              f"{within or 'none'} of {int((rep['algorithm'] == 'dqn').sum())}")
    summary = " ".join(R.summary_sentences(store, claims, replica))
    assert "replica" not in summary and "ablations" not in summary


def test_each_row_the_replica_misses_gets_one_sentence_that_says_which_way(store, monkeypatch):
    rep = R.reproduction(store)
    missed = rep[rep["replica_position"].isin(["below", "above"])]
    sentences = R.unexplained_sentences(store)
    assert len(sentences) == len(missed) > 0
    for (_, r), s in zip(missed.iterrows(), sentences):
        assert s.startswith(f"{r['name']}: the replica's") and f"is {r['replica_position']}" in s
        if r["ours_position"] == "within":
            assert "no defect is needed" in s
        else:
            assert ("short of it" in s) == (r["replica_position"] == "below")
            assert ("overshoot" in s) == (r["replica_position"] == "above")
    # the single defect named is Table 14's: the one closest to the published value
    from rlstudy.report import explain

    row = missed[missed["ours_position"] != "within"].iloc[0]
    others = [i for i in store.runs.index if i.startswith("dqn/") and i != row["run_id"]][:3]
    singles = {row["run_id"]: [(f"defect {k + 1} (x)", run) for k, run in enumerate(others)]}
    monkeypatch.setattr(explain, "single_defects", lambda _store: singles)
    label, per_episode = explain.closest_single(store, row, singles)
    pub = row["published_per_episode"]
    assert all(abs(per_episode - pub) <= abs(store.seed_regrets(r).mean()
                                              / store.matrix(r).shape[1] - pub) for r in others)
    said = explain.unexplained_sentences(store)[list(missed["name"]).index(row["name"])]
    assert f"{label} comes closest" in said
    table = explain.explain_table(store).set_index("Row")
    assert table.loc[row["name"], "Closest single defect (per episode)"].startswith(label)
    short = explain.explain_table(store, missed_only=True)
    assert list(short["Row"]) == list(missed["name"])  # here the replica misses every row


def test_reproduction_places_each_row_against_the_published_value(store):
    rep = R.reproduction(store).set_index("name")
    assert len(rep) == len(ROWS) - 2 and rep.loc["T1.1", "published"] == 160185.8
    for _name, r in rep.iterrows():
        ci = r["ours_ci"]
        want = ("below" if ci.high < r["published"] else "above" if ci.low > r["published"]
                else "within")
        assert r["ours_position"] == want and r["replica_ci"] is not None
    table = R.summary_table(store, R.check_claims(store)).set_index("Part")
    b, w, a = (int(x) for x in table.loc["All", "Ours: below / within / above published"]
               .split(" / "))
    assert (b, w, a) == tuple((rep["ours_position"] == k).sum() for k in
                              ("below", "within", "above"))
    text = " ".join(R.summary_sentences(store, R.check_claims(store)))
    for algo, name in (("dqn", "Dueling DQN"), ("reinforce", "REINFORCE")):
        part = rep[rep["algorithm"] == algo]
        below, within = int((part["ours_position"] == "below").sum()), \
            int((part["ours_position"] == "within").sum())
        assert (f"{name}'s regret is" in text and (
            f"below them on all {len(part)} rows" in text if below == len(part)
            else f"below them on {below} of {len(part)} rows" in text)) or \
            f"{name}'s corrected rows hold the published value on {within} of" in text


def test_a_replica_that_holds_the_published_value_is_marked(tmp_path):
    """Opposite data, opposite marks: the replica's interval holds the published value (✓)
    or misses it."""
    def one(published: float) -> str:
        root = tmp_path / str(published)
        raw = dict(algorithm="dqn", env="CartPole-v1", episodes=40, table=1, row=1,
                   published_regret=published)
        write_run(root / "dqn/cartpole/a", raw, speed=2.0, seed=1)
        write_run(root / "replica/dqn/cartpole/a", raw, speed=1.0, noise=0.05, seed=2,
                  variant="replica")
        store = R.load_runs(root)
        rep = R.reproduction(store).iloc[0]
        return rep["replica_position"], R.format_table(store, 1).iloc[0][
            "Ours / replica vs published"], R.explain_table(store).iloc[0]["Replica holds it?"]

    store_mean = None
    probe = tmp_path / "probe"
    write_run(probe / "replica/dqn/cartpole/a", dict(algorithm="dqn", env="CartPole-v1",
              episodes=40, table=1, row=1), speed=1.0, noise=0.05, seed=2, variant="replica")
    store_mean = R.load_runs(probe).runs["regret_mean"].iloc[0]
    inside, far = one(round(store_mean, 1)), one(round(store_mean * 10, 1))
    assert inside[0] == "within" and inside[1].endswith("✓ within") and inside[2] == "yes"
    assert far[0] == "below" and not far[1].endswith("✓ within") and far[2] == "no (lower)"


def test_claims_on_the_replica_and_what_changes(store):
    ours, replica = R.check_claims(store), R.check_claims(store, series="replica")
    assert len(replica) > 10 and all(c.verdict in ("confirmed", "refuted", "equivalent",
                                                   "inconclusive") for c in replica)
    compared = R.claims_compared(ours, replica)
    assert len(compared) == len(ours)
    assert set(compared["Reading"]) <= {"true of both codes", "true of the original's code only",
                                        "true of the corrected code only", "true of neither",
                                        "undecided"}
    changed = R.changed_claims(ours, replica)
    assert all(c.verdict != q.verdict for c, q in changed)


def test_failure_table_finds_a_seed_that_never_learns(tmp_path):
    raw = dict(algorithm="reinforce", env="Acrobot-v1", episodes=60, table=7, row=1,
               published_regret=150000.0, seeds=[0, 1, 2])
    run = write_run(tmp_path / "reinforce/acrobot/a", raw, speed=2.0, seed=3)
    import pandas as pd

    returns = pd.read_csv(run / "returns.csv")
    returns.loc[returns["seed"] == 1, "return"] = -500.0  # seed 1 never reaches the goal
    returns.to_csv(run / "returns.csv", index=False)
    store = R.load_runs(tmp_path)
    failures = R.failure_table(store)
    assert list(failures["Seeds that never learn: ours / replica"]) == [f"1 of 3 {_cp(1, 3)} / –"]
    regrets = (-store.matrix("reinforce/acrobot/a")).sum(axis=1)
    assert failures.iloc[0]["Ours: all seeds / without them"] == (
        f"{regrets.mean() / 1000:,.1f}k / {regrets[[0, 2]].mean() / 1000:,.1f}k")


def test_failure_table_lists_a_row_whose_replica_alone_never_learns(tmp_path):
    raw = dict(algorithm="reinforce", env="Acrobot-v1", episodes=60, table=7, row=1,
               published_regret=150000.0, seeds=[0, 1, 2])
    write_run(tmp_path / "reinforce/acrobot/a", raw, speed=2.0, seed=3)
    run = write_run(tmp_path / "replica/reinforce/acrobot/a", dict(raw, critic_trained=False),
                    speed=2.0, seed=4, variant="replica")
    import pandas as pd

    store = R.load_runs(tmp_path)
    assert R.failure_table(store).empty  # every seed of both runs learns
    returns = pd.read_csv(run / "returns.csv")
    returns.loc[returns["seed"] == 2, "return"] = -500.0
    returns.to_csv(run / "returns.csv", index=False)
    failures = R.failure_table(R.load_runs(tmp_path))
    assert list(failures["Row"]) == ["T7.1"]
    assert list(failures["Seeds that never learn: ours / replica"]) == [
        f"0 of 3 {_cp(0, 3)} / 1 of 3 {_cp(1, 3)}"]
    rows = R.findings.rows_frame(R.load_runs(tmp_path)).iloc[0]
    assert (rows["n_seeds"], rows["n_learned"], rows["replica_n_seeds"],
            rows["replica_n_learned"]) == (3, 3, 3, 2)
    stuck = scipy.stats.binomtest(1, 3).proportion_ci(method="exact")  # the replica's 1 of 3
    assert rows["replica_learned_low"] == pytest.approx(1 - stuck.high)
    assert rows["replica_learned_high"] == pytest.approx(1 - stuck.low)
    assert rows["learned_high"] == 1.0 and rows["learned_low"] < 0.5  # 3 of 3 learn


def _cp(k: int, n: int) -> str:
    """'(1–91%)': the exact (Clopper-Pearson) 95% interval of k / n as the table prints it."""
    ci = scipy.stats.binomtest(k, n).proportion_ci(method="exact")
    return f"({100 * ci.low:.0f}–{100 * ci.high:.0f}%)"


def test_other_runs_are_listed(tmp_path, runs_root):
    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    write_run(root / "dqn/cartpole/my-own", dict(algorithm="dqn", env="CartPole-v1",
                                                 episodes=30, label="my own run"))
    store = R.load_runs(root)
    others = R.other_runs_table(store, A.ablation_runs())
    assert list(others["run_id"]) == ["dqn/cartpole/my-own"]
    assert others.iloc[0]["Run"] == "my own run" and others.iloc[0]["Env"] == "CartPole-v1"


def test_a_users_variant_of_a_row_is_set_beside_it(tmp_path, runs_root):
    """A copy of Table 1 row 1 (its table and row dropped) at another learning rate: beside
    that row, the one field that differs, both regrets and the difference's interval."""
    from report_fixtures import SM

    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    write_run(root / "dqn/cartpole/my-lr", dict(SM, algorithm="dqn", env="CartPole-v1",
                                                aggregation="mean", episodes=60,
                                                learning_rate=5.0e-4, label="lr 5e-4"))
    write_run(root / "dqn/mountaincar/elsewhere", dict(SM, algorithm="dqn",
                                                       env="Acrobot-v1", aggregation="mean",
                                                       episodes=20, gamma=0.5,
                                                       label="other env"), seed=3)
    store = R.load_runs(root)
    others = R.other_runs_table(store, A.ablation_runs()).set_index("run_id")
    mine = others.loc["dqn/cartpole/my-lr"]
    assert mine["Beside"] == "Table 1, row 1 (Dueling DQN)"
    assert mine["Differs from it"] == "lr 5e-4 (the row: 1e-4)"
    assert mine["Regret [95% CI]"].count("[") == 3 and "difference" in mine["Regret [95% CI]"]
    assert mine["Episodes × seeds"] == "60 × 5 (the row: 60 × 5)"
    other = others.loc["dqn/mountaincar/elsewhere"]
    assert other["Beside"].startswith("Table 3, row")  # Acrobot, type 1: fewest differences
    assert "γ 0.5 (the row: 0.99)" in other["Differs from it"]
    assert "first 20 episodes" in other["Regret [95% CI]"]


def test_every_figure_has_alt_text_and_a_numbered_caption(store):
    import matplotlib
    matplotlib.use("Agg")

    html = R.figure_html(*R.scatter_plot(store, 7))
    assert html.startswith('<figure class="rl-figure"><img alt="Figure 7: ')
    assert "<b>Figure 7:</b>" in html
    fig, caption = R.claims_forest(R.check_claims(store), 8)
    assert fig is not None and caption.startswith("Figure 8:")
    fig.clf()


def test_numbers_are_formatted_one_way_per_quantity():
    from rlstudy.report import text as T

    assert T.fmt_regret(-1234.0) == "\u22121.2k" and T.fmt_regret(160185.8) == "160.2k"
    assert T.fmt_return(-100.0) == "\u2212100.0" and T.fmt_bar(-100.0) == "\u2212100"
    assert T.fmt_bar(475.0) == "475" and T.fmt_pct(-0.5) == "\u221250%"
    assert T.fmt_minutes(3732.0) == "62.2" and T.fmt_minutes(None) == "–"
    assert T.fmt_lr(1e-3) == "1e-3"  # an exponent keeps its hyphen: 1e-3, as in the configs
    assert T.fmt_number(-1e-5) == "\u22121e-05" and T.fmt_return(2.5, signed=True) == "+2.5"
    assert T.fmt_return(-2.5, signed=True) == "\u22122.5"


def test_one_check_per_claim_never_the_same_runs_twice(store):
    """Every claim is checked once: ids are unique, and no two checks of one claim text
    read the same runs; a figure's claims read its widest runs (the 8-seed runs of
    Figure 5 here), never its 5-seed rows beside them."""
    claims = R.check_claims(store)
    ids = [c.id for c in claims]
    assert len(ids) == len(set(ids))
    seen = {(c.text.split(" (")[0], c.runs) for c in claims if c.runs}
    assert len(seen) == sum(1 for c in claims if c.runs)
    texts = [c.text.split(" (")[0] for c in claims if c.section.startswith("REINFORCE on Cart")]
    assert texts.count("The baseline lowers the variance across seeds") == 1
    spread = next(c for c in claims if c.id == "reinforce-cartpole/baseline-spread")
    assert all("fig5-" in r for r in spread.runs) and spread.result.n_a == 8


def test_a_best_row_claim_awaits_its_fresh_seeds(store):
    best = [c for c in R.check_claims(store) if c.id.endswith("/best-row")]
    assert best and all(c.verdict == "inconclusive" for c in best)
    assert any(c.reason.startswith("awaiting its runs: params/") and "-fresh.yaml" in c.reason
               for c in best)


def test_the_findings_files_have_the_issues_columns_and_the_same_bytes_twice(store, tmp_path):
    ours, replica = R.check_claims(store), R.check_claims(store, series=R.REPLICA)
    first = R.write_findings(tmp_path / "a", store, ours, replica)
    again = R.write_findings(tmp_path / "b", R.load_runs(store.root), R.check_claims(store),
                             R.check_claims(store, series=R.REPLICA))
    for k in ("claims", "rows"):
        assert first[k].read_bytes() == again[k].read_bytes()
    claims = pd.read_csv(first["claims"])
    assert list(claims.columns) == ["claim_id", "claim", "quantity", "runs", "n_a", "n_b",
                                    "estimate", "low", "high", "clipped", "test", "p", "p_holm",
                                    "outcome_ours", "outcome_replica"]
    assert len(claims) == len(ours) and claims["claim_id"].is_unique
    tested = claims["p"].notna()
    assert (claims.loc[tested, "p_holm"] >= claims.loc[tested, "p"] - 1e-12).all()
    rows = pd.read_csv(first["rows"])
    assert list(rows.columns) == ["table", "row", "published", "ours_mean", "ours_sd",
                                  "ours_low", "ours_high", "replica_mean", "replica_sd",
                                  "replica_low", "replica_high", "n_seeds", "n_learned",
                                  "learned_low", "learned_high", "replica_n_seeds",
                                  "replica_n_learned", "replica_learned_low",
                                  "replica_learned_high"]
    assert (rows["n_learned"] <= rows["n_seeds"]).all()


def test_a_best_row_claim_is_decided_on_its_fresh_seeds_once_they_are_run(tmp_path, runs_root,
                                                                          store):
    """Run the awaited '-fresh' rows (seeds 5-9) and the claim reads them, not seeds 0-4."""
    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    for c in R.check_claims(store):
        if not c.id.endswith("/best-row") or not c.reason.startswith("awaiting"):
            continue
        for path in c.reason.split(": ", 1)[1].split(", "):
            run_id = path[len("params/"):-len(".yaml")]
            cfg = dict(store.config(run_id[:-len("-fresh")]), seeds=[5, 6, 7, 8, 9])
            for k in ("table", "row", "figure", "published_regret"):
                cfg.pop(k, None)
            write_run(root / run_id, cfg, seed=5)
    fresh = R.load_runs(root)
    best = [c for c in R.check_claims(fresh) if c.id.endswith("/best-row")]
    assert best and all(not c.reason.startswith("awaiting") for c in best)
    assert all(c.sentence.startswith("On fresh seeds") for c in best)
    assert all(any(r.endswith("-fresh") for r in c.runs) for c in best)


def test_every_inference_of_the_original_is_checked_or_says_why_not(store):
    """The appendix's list: each inference names checks that exist, or why none does; and
    every check the report runs covers some inference."""
    from rlstudy.report.original import INFERENCES

    ids = {c.id for c in R.check_claims(store)}
    named = {cid for inf in INFERENCES for cid in inf.checks}
    matched = {f"reinforce-{env}/baseline-matched" for env in ("cartpole", "acrobot")}
    assert named - ids <= matched, named - ids  # those need the matched ablation runs
    assert ids <= named, ids - named
    assert all(bool(inf.checks) != bool(inf.untested) for inf in INFERENCES)
    table = R.inferences_table(R.check_claims(store))
    assert len(table) == len(INFERENCES)
    assert table["Checked by (our verdict)"].str.startswith("not tested: ").sum() == sum(
        not inf.checks for inf in INFERENCES)


@pytest.mark.slow
def test_the_report_notebook_runs_where_jupyterlab_starts_it(tmp_path, runs_root):
    """Opened in JupyterLab, report.ipynb's kernel starts in notebooks/: its default
    runs_dir ("reports/runs") is the project root's, found above that folder."""
    from conftest import papermill_command

    project = tmp_path / "project"
    (project / "params").mkdir(parents=True)
    (project / "notebooks").mkdir()
    shutil.copytree(runs_root, project / "reports/runs")
    out = tmp_path / "report.ipynb"
    env = {k: v for k, v in os.environ.items() if k != layout.ROOT_ENV}
    proc = subprocess.run(papermill_command(REPO / "notebooks/report.ipynb", out, "-p",
                                            "profile", "smoke", "-p", "params_dir", "",
                                            cwd=project / "notebooks"),
                          cwd=project / "notebooks", capture_output=True, text=True,
                          timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = out.read_text()
    n = len(R.load_runs(runs_root).runs)
    assert f"from {n} finished runs" in text
