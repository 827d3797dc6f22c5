"""Report: runs -> tables, figures, claims; and the smoke report built end to end."""

import json
import re
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from html import escape as html_escape

from rlstudy.report import ablations as A
from rlstudy import layout
from rlstudy import report as R
from rlstudy.metrics import regret
from rlstudy.layout import relative_path

sys.path.insert(0, str(Path(__file__).parent))
from report_fixtures import (ROWS, extra_run_ids, write_all_runs, write_extra_runs,  # noqa: E402
                             write_run)

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def runs_root(tmp_path_factory) -> Path:
    return write_extra_runs(write_all_runs(tmp_path_factory.mktemp("runs") / "runs"))


@pytest.fixture(scope="module")
def store(runs_root) -> R.RunStore:
    return R.load_runs(runs_root)


def test_profile_layout():
    assert (layout.runs_root("full"), layout.profile_root("full")) == (Path("reports/runs"),
                                                                       Path("reports"))
    assert (layout.runs_root("smoke"), layout.profile_root("smoke")) == (
        Path("reports/profiles/smoke/runs"), Path("reports/profiles/smoke"))


def test_every_table_row_and_figure_found(store):
    assert store.runs["table"].notna().sum() == len(ROWS) - 2  # Figure 4's runs have no table
    assert not store.skipped and len(store.runs) == len(ROWS) + len(extra_run_ids())
    for t, spec in R.SEED_TABLES.items():
        rows = R.table_rows(store, t)
        assert list(rows["row"]) == list(range(1, spec.n_rows + 1))
        shown = R.format_table(rows, t)
        assert "Published regret" in shown.columns and len(shown) == spec.n_rows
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
    assert any(c.verdict is None and "Figure 2" in c.sentence for c in claims)
    assert "3 item(s) missing" in R.missing_html(missing)


def test_figure_falls_back_to_the_seed_rows(tmp_path):
    for name, agg, table in [("a", "mean", 1), ("b", "max", 2)]:
        write_run(tmp_path / "dqn/cartpole" / name,
                  dict(algorithm="dqn", env="CartPole-v1", aggregation=agg, episodes=20,
                       table=table, row=1))
    store = R.load_runs(tmp_path)
    assert list(R.figure_curves(store, 2)) == ["type 1 (mean)", "type 2 (max)"]


def _fig2_claim(tmp_path: Path, type1_speed: float, type2_speed: float):
    for name, agg, table, speed in [("t1", "mean", 1, type1_speed), ("t2", "max", 2, type2_speed)]:
        write_run(tmp_path / "dqn/cartpole" / name,
                  dict(algorithm="dqn", env="CartPole-v1", aggregation=agg, episodes=200,
                       table=table, row=1, figure=2), speed=speed, noise=0.02, seed=1)
    store = R.load_runs(tmp_path)
    claims = [c for c in R.check_claims(store) if c.text.startswith("Type 1 has lower regret")
              and "Figure 2" in c.text]
    return store, claims[0]


def test_claim_verdict_follows_the_data(tmp_path):
    store, good = _fig2_claim(tmp_path / "a", 2.0, 1.0)
    _, bad = _fig2_claim(tmp_path / "b", 1.0, 2.0)
    assert good.verdict is True and bad.verdict is False
    t1 = regret(store.returns["dqn/cartpole/t1"], 500.0).mean()
    assert f"{t1:,.1f}" in good.sentence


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
    for i, ab in enumerate(A.ABLATIONS, start=1):  # the section beyond the seed
        assert f"9.{i} {ab.title}" in html.replace("&#x27;", "'") and f"<b>Table 9.{i}:</b>" in html
    assert "cannot be decided yet" not in html and "missing:" not in html
    assert "Figure 5 with 8 seeds" in html and "Figure 6 with 8 seeds" in html
    assert "evaluation return [95% CI]" in html and "not resolved with" in html
    assert len(re.findall(r'<img[^>]+src="data:image/png;base64,', html)) >= 5 + 4
    assert "<script" not in html and R.external_refs(html) == []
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
    assert np.isfinite(R.convergence_window(4))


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
    assert (t["seed-steps/s"].astype(float) > 0).all()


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
