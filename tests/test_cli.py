"""The command line, run as a user would: ``python -m rlstudy ...`` in a subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from rlstudy.cli import build_parser, parse_seeds

TINY = """# a tiny DQN run for the CLI test
algorithm: dqn
env: CartPole-v1
episodes: 50
seeds: [0, 1, 2]
shared_hidden: 8
value_hidden: 16
advantage_hidden: 16
batch_size: 8
device: cpu
"""


def rlstudy(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "rlstudy", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_help_lists_every_command(tmp_path):
    proc = rlstudy("--help", cwd=tmp_path)
    assert proc.returncode == 0
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert "run" in sub.choices
    for name in sub.choices:
        assert f"    {name} " in proc.stdout, name
    assert "``" not in proc.stdout  # plain text, no reST markup


@pytest.mark.parametrize("command", ["run", "sweep", "report", "bench"])
def test_every_command_and_option_has_help(command):
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    parser = sub.choices[command]
    assert parser.description, command
    for action in parser._actions:
        assert action.help, (command, action.dest)


def test_run_help_shows_what_each_field_means(tmp_path):
    proc = rlstudy("run", "--help", cwd=tmp_path)
    assert proc.returncode == 0
    assert "aggregation_scope" in proc.stdout and "per state" in proc.stdout
    assert "time_limit_as_termination" in proc.stdout and "--threads" in proc.stdout


def test_run_writes_into_an_ignored_scratch_folder_by_default(tmp_path):
    (tmp_path / "tiny.yaml").write_text(TINY)
    proc = rlstudy("run", "tiny.yaml", "--episodes", "2", "--seeds", "0", "--quiet", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "reports/scratch/latest/curve.png").is_file()
    assert (tmp_path / "reports/scratch/latest/meta.json").is_file()
    root = Path(__file__).resolve().parents[1]
    ignored = subprocess.run(["git", "check-ignore", "-q", "reports/scratch/latest/meta.json"],
                             cwd=root)
    assert ignored.returncode == 0


@pytest.mark.skipif(__import__("torch").cuda.is_available(), reason="a GPU is present")
def test_cuda_without_a_gpu_is_one_line_naming_the_file(tmp_path):
    (tmp_path / "gpu.yaml").write_text(TINY.replace("device: cpu", "device: cuda"))
    proc = rlstudy("run", "gpu.yaml", "--episodes", "2", "--quiet", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("error: gpu.yaml: field 'device': 'cuda'")
    assert "use device: auto" in proc.stderr


def test_run_trains_on_one_torch_thread_unless_told(tmp_path, monkeypatch):
    """``run --threads`` defaults to 1 and reaches rlstudy.train (0: torch's own setting)."""
    import rlstudy as package
    from rlstudy.cli import main

    run = next(a for a in build_parser()._actions if a.dest == "command").choices["run"]
    assert run.get_default("threads") == 1
    assert build_parser().parse_args(["run", "x.yaml"]).threads == 1
    assert build_parser().parse_args(["run", "x.yaml", "--threads", "0"]).threads is None
    seen = []
    real = package.train
    # rlstudy.train is the package's lazy name for rlstudy.train.train (the package ignores
    # assignments to it): spy on the function where it lives
    module = __import__("importlib").import_module("rlstudy.train")

    def spy(cfg, progress=False, **kwargs):
        seen.append(kwargs)
        return real(cfg, progress, **kwargs)

    monkeypatch.setattr(module, "train", spy)
    (tmp_path / "tiny.yaml").write_text(TINY)
    for extra in ([], ["--threads", "2"]):
        assert main(["run", str(tmp_path / "tiny.yaml"), "--episodes", "1", "--seeds", "0",
                     "--out", str(tmp_path / "out"), "--quiet", *extra]) == 0
    assert seen == [{"threads": 1}, {"threads": 2}]


def test_a_reversed_seed_range_says_so():
    with pytest.raises(ValueError, match="the range 3-1 is reversed; write 1-3"):
        parse_seeds("3-1")


def test_run_writes_the_runs_files(tmp_path):
    params = tmp_path / "tiny.yaml"
    params.write_text(TINY)
    out = tmp_path / "out"
    proc = rlstudy("run", str(params), "--episodes", "3", "--seeds", "0,1", "--out", str(out),
                   "--quiet", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "regret" in proc.stdout
    df = pd.read_csv(out / "returns.csv")
    assert len(df) == 6 and sorted(set(df["seed"])) == [0, 1]
    assert sorted(set(df["episode"])) == [0, 1, 2]
    meta = json.loads((out / "meta.json").read_text())
    assert meta["config"]["episodes"] == 3 and meta["seeds"] == [0, 1]
    assert meta["params_file"] == str(params)


@pytest.mark.parametrize(("line", "field"), [
    ("learning_rate: 1e-4", "learning_rate"),
    ("learning_rat: 1.0e-3", "learning_rat"),
])
def test_bad_params_exit_2_with_one_line(tmp_path, line, field):
    params = tmp_path / "bad.yaml"
    params.write_text(TINY + line + "\n")
    proc = rlstudy("run", str(params), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert str(params) in lines[0] and f"'{field}'" in lines[0]
    assert not (tmp_path / "out").exists()


def test_missing_params_file_exits_2(tmp_path):
    proc = rlstudy("run", "nope.yaml", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == ["error: nope.yaml: no such params file"]


@pytest.mark.parametrize(("text", "seeds"), [
    ("0,1,2", [0, 1, 2]), ("0-4", [0, 1, 2, 3, 4]), ("3", [3]), ("0-1, 5", [0, 1, 5]),
])
def test_parse_seeds(text, seeds):
    assert parse_seeds(text) == seeds


def test_bad_seeds_flag_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(["run", "x.yaml", "--seeds", "a,b"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seeds" in err and "see python -m rlstudy run --help" in err


def test_each_commands_help_line_is_its_modules():
    """The list of commands (its modules not imported) says what each command's module does."""
    from rlstudy.cli import COMMANDS

    full = next(a for a in build_parser()._actions if a.dest == "command")
    for name in COMMANDS:
        lazy = next(a for a in build_parser("")._actions if a.dest == "command")
        shown = {c.dest: c.help for c in lazy._choices_actions}
        assert shown[name] == {c.dest: c.help for c in full._choices_actions}[name], name


@pytest.mark.parametrize("args", [["--help"], ["run", "--help"], ["sweep", "--help"],
                                  ["bench", "--help"], ["nosuch"], ["run"],
                                  ["run", "x.yaml", "--episodes", "many"]])
def test_help_and_usage_errors_are_quick_and_load_no_torch(tmp_path, args):
    """--help and argument errors in well under 2 s: no torch, no report loaded for them."""
    import time

    code = ("import sys, runpy; sys.argv = ['rlstudy', *sys.argv[1:]]\n"
            "try:\n    runpy.run_module('rlstudy', run_name='__main__')\n"
            "except SystemExit as e:\n"
            "    heavy = [m for m in ('torch', 'rlstudy.report', 'scipy') if m in sys.modules]\n"
            "    print('LOADED', heavy, file=sys.stderr); raise\n")
    t = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code, *args], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    took = time.perf_counter() - t
    assert proc.returncode in (0, 2), proc.stderr
    assert "LOADED []" in proc.stderr, proc.stderr
    busy = max(1.0, os.getloadavg()[0] / (os.cpu_count() or 1))  # more only under load
    assert took < 2.0 * busy, f"{args}: {took:.1f} s"


def test_report_refuses_two_params_files_for_one_table_row(tmp_path):
    """Two params files claiming one table row: the report stops with one line naming both
    (exit 2) before it reads a run."""
    params = tmp_path / "params" / "dqn" / "cartpole"
    params.mkdir(parents=True)
    row = "algorithm: dqn\nenv: CartPole-v1\ntable: 1\nrow: 1\nepisodes: 5\n"
    (params / "a.yaml").write_text(row)
    (params / "b.yaml").write_text(row + "learning_rate: 5.0e-4\n")
    proc = rlstudy("report", "--params-dir", "params", "--runs-root", "runs", cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "params/dqn/cartpole/a.yaml" in lines[0] and \
        "params/dqn/cartpole/b.yaml" in lines[0] and "Table 1, row 1" in lines[0], proc.stderr
