"""rlstudy.report.cross_cpu: the committed runs beside a retrain on another kind of CPU."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd

from report_fixtures import rewrite
from rlstudy import report as R
from rlstudy.report import cross_cpu as X


def _claims(store: R.RunStore) -> tuple[list, list]:
    return R.check_claims(store), R.check_claims(store, series=R.REPLICA)


def test_a_retrain_that_gives_the_same_returns_holds_everything(store):
    x = X.cross_cpu_facts(store, store, _claims(store), _claims(store))
    n_rows = len(R.reproduction(store))
    assert x.ours_held == (n_rows, n_rows)
    assert x.ours_same[0] == x.ours_same[1] == len(R.explain.checked_claims(R.check_claims(store)))
    assert x.replica_same[0] == x.replica_same[1] > 0
    rows, moved = X.cross_cpu_table(x)
    assert len(rows) == n_rows and moved.empty
    assert all(", inside" in cell for cell in rows.iloc[:, 1])
    sentence = X.cross_cpu_sentence(x)
    assert f"on {n_rows} of {n_rows} table rows of ours" in sentence


def test_a_row_whose_retrained_mean_leaves_the_interval_is_counted_and_named(
        tmp_path: Path, runs_root: Path):
    other = tmp_path / "runs"
    shutil.copytree(runs_root, other)
    run = other / "dqn/cartpole/type1_row1"
    returns = pd.read_csv(run / "returns.csv")
    returns["return"] = 9.0  # every episode near the worst: regret far above the interval
    rewrite(run, "returns.csv", returns)
    meta = json.loads((run / "meta.json").read_text())
    meta["machine"] = {"platform": "x", "cpu": "Some CPU", "vector": ["avx2"],
                       "kernel_env": {"OPENBLAS_CORETYPE": "Haswell"}}
    (run / "meta.json").write_text(json.dumps(meta))
    committed, retrained = R.load_runs(runs_root), R.load_runs(other)
    x = X.cross_cpu_facts(committed, retrained, _claims(committed), _claims(retrained))
    n_rows = len(R.reproduction(committed))
    assert x.ours_held == (n_rows - 1, n_rows)
    rows, _ = X.cross_cpu_table(x)
    (out,) = [r for _, r in rows.iterrows() if ", outside" in r.iloc[1]]
    assert out["Row"] == "T1.1"
    assert "Some CPU with avx2: 1 runs" in x.retrained
    assert "(no CPU facts recorded)" in x.committed


def test_a_claim_whose_verdict_moves_is_listed_with_both_verdicts(store):
    import dataclasses

    ours, rep = _claims(store)
    ours = list(R.explain.checked_claims(ours).values())
    moved = [dataclasses.replace(c, verdict="refuted" if c.verdict != "refuted" else "confirmed")
             if i == 0 else c for i, c in enumerate(ours)]
    x = X.cross_cpu_facts(store, store, (ours, rep), (moved, rep))
    assert x.ours_same == (len(ours) - 1, len(ours))
    _, table = X.cross_cpu_table(x)
    assert list(table["Claim"]) == [ours[0].text]
    assert table.iloc[0, 1] == f"{ours[0].verdict} → {moved[0].verdict}"


def test_cross_profiles_are_the_cpu_profiles(tmp_path: Path):
    (tmp_path / "profiles").mkdir()
    for name in ("full", "smoke", "cpu-some-kind"):
        (tmp_path / "profiles" / f"{name}.yaml").write_text("{}\n")
    assert X.cross_profiles(tmp_path) == ["cpu-some-kind"]
    assert X.load_cross(tmp_path, tmp_path / "reports") == {}  # no runs yet
