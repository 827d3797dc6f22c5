"""rlstudy.report.provenance: timing and where the numbers come from.

Wall time per run, the sweeps' elapsed and busy time, and the runs' commits, versions and
machines.
"""

import pandas as pd
import pytest

from report_fixtures import write_run
from rlstudy import report as R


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


def test_busy_time_leaves_out_the_pauses_between_runs():
    metas = [{"finished_at": "2026-01-01T00:10:00+00:00", "wall_time_s": 600.0},  # 00:00-00:10
             {"finished_at": "2026-01-01T00:08:00+00:00", "wall_time_s": 300.0},  # 00:03-00:08
             {"finished_at": "2026-01-01T00:25:00+00:00", "wall_time_s": 300.0},  # 00:20-00:25
             {"wall_time_s": 5.0}]  # no timestamp: left out
    assert R.busy_s(metas) == pytest.approx(15 * 60.0)
    assert R.elapsed_s(metas) == pytest.approx(25 * 60.0)
    assert R.busy_s([{"wall_time_s": 1.0}]) is None


@pytest.fixture
def timed(tmp_path) -> R.RunStore:
    """Two study runs trained 60 s and 120 s and a replica run 30 s, all finished at the same
    moment (report_fixtures' meta.json: 2024-01-01 00:00 UTC, commit 0…0, 2 CPUs)."""
    raw = dict(algorithm="dqn", env="CartPole-v1", episodes=10)
    write_run(tmp_path / "dqn/cartpole/a", raw, wall_time_s=60.0)
    write_run(tmp_path / "dqn/cartpole/b", raw, wall_time_s=120.0, seed=1)
    write_run(tmp_path / "replica/dqn/cartpole/a", raw, wall_time_s=30.0, seed=2,
              variant="replica")
    return R.load_runs(tmp_path)


def test_provenance_table_sums_the_runs_records(timed):
    table = dict(R.provenance_table(timed, "smoke").to_numpy())
    assert table["profile (the settings the runs were trained with)"] == "smoke"
    assert table["runs"] == "3"
    assert table["training time summed over the runs (one core each)"] == "3.5 min"
    # all finish together: the longest run spans both the elapsed and the busy time
    assert table["wall time while at least one run trained"].startswith("2.0 min")
    assert table["first run's start to last run's finish"].startswith("2.0 min")
    assert table["runs finished"] == "2024-01-01T00:00:00+00:00 … 2024-01-01T00:00:00+00:00"
    assert table["git commits of the runs (each run's is in its record)"] == "0" * 40
    assert table["machines of the runs"] == "2 CPUs, x86_64, test"
    assert table["devices"] == "cpu"
    assert table["version: python (runs)"] == "3.11"
    assert table["version: rlstudy (runs)"] == "0.1.0"


def test_timing_summary_keeps_the_replica_apart(timed, tmp_path):
    summary = R.timing_summary(timed).set_index("Part")
    assert list(summary.index) == ["Dueling DQN, CartPole-v1 (replica)",
                                   "Dueling DQN, CartPole-v1 (study)"]
    assert summary["Runs"].tolist() == [1, 2] and summary["Seeds"].tolist() == [5, 10]
    assert summary["Training (min)"].tolist() == ["0.5", "3.0"]
    steps = sum(int(pd.read_csv(tmp_path / f"dqn/cartpole/{n}/returns.csv")["length"].sum())
                for n in ("a", "b"))
    assert summary.loc["Dueling DQN, CartPole-v1 (study)", "Env steps/s"] == f"{steps / 180:,.0f}"


def test_the_machine_line_names_the_cpu_where_the_record_has_it():
    from rlstudy.report.provenance import _machine

    base = {"cpus": 2, "processor": "x86_64", "platform": "Linux"}
    assert _machine(base) == "2 CPUs, x86_64, Linux"  # records made before the CPU was kept
    assert _machine({**base, "cpu": "AMD EPYC", "vector": ["avx2"]}) == \
        "2 CPUs, x86_64, Linux, AMD EPYC (avx2)"
    assert _machine({**base, "cpu": "Old", "vector": []}) == "2 CPUs, x86_64, Linux, Old (no AVX2)"
    assert _machine(None) is None


def test_the_provenance_says_what_reproduces_where(store):
    """The machines the runs were made on, and that bit for bit holds per kind of CPU."""
    table = R.provenance_table(store, "full").set_index("item")["value"]
    said = table["what reproduces where"]
    assert said.startswith("made on ") and "on one kind of CPU" in said
    assert "make verify" in said
