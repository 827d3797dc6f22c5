"""The sweep: profiles, content hashes, planning, and cached parallel papermill runs."""

from __future__ import annotations

import ast
import contextlib
import fcntl
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rlstudy.sweep.command
from rlstudy.cli import main
from rlstudy.config import ConfigError, config_to_dict, load_config, make_config, with_overrides
from rlstudy.layout import FULL_PROFILE, run_dir, study_extra
from rlstudy.report.store import load_runs, study_runs, table_runs
from rlstudy.sweep import (
    Ended,
    algorithm_modules,
    code_digest,
    library_digest,
    load_profile,
    module_digests,
    module_file,
    notebook_digest,
    papermill_env,
    papermill_job,
    params_digest,
    plan,
    run_sweep,
)
from rlstudy.sweep.cost import COST_MODEL, CostModel, Timing, fit_cost_model
from rlstudy.sweep.hashing import NOT_HASHED

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"

DQN = """# a tiny DQN run
algorithm: dqn
env: CartPole-v1
learning_rate: 1.0e-3
seeds: [0, 1]
label: "tiny dqn"
"""
REINFORCE = """algorithm: reinforce
env: CartPole-v1
baseline: true
learning_rate: 1.0e-2
seeds: [0, 1]
"""
DERIVED = DQN.replace("seeds: [0, 1]", "seeds: [1]").replace(
    'label: "tiny dqn"', 'label: "derived"\nresults_from: params/dqn/cartpole/a.yaml')


def _tree(tmp_path: Path, files: dict[str, str], profile: str = "episodes: 2\n") -> Path:
    for rel, text in files.items():
        p = tmp_path / "params" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    (tmp_path / "params" / "profiles").mkdir(parents=True, exist_ok=True)
    (tmp_path / "params" / "profiles" / "tiny.yaml").write_text(profile)
    shutil.copy(ROOT / "environment.txt", tmp_path / "environment.txt")
    return tmp_path


def _sweep(tmp: Path, capsys, *args: str) -> tuple[int, str]:
    rc = main(["sweep", "--root", str(tmp), "--notebooks", str(NOTEBOOKS), "--profile", "tiny",
               *args])
    return rc, capsys.readouterr().out


#: One finished run's line: status, run name, wall time. Searched, not anchored at the line's
#: start: Ray's driver prints its own "(raylet) ..." messages from a thread, and one can land in
#: front of a sweep line on the same line.
FINISHED = re.compile(r"(done|FAILED) {2,}(\S+) +\d+(?:\.\d+)? s\b(.*)")


def _finished(out: str) -> list[tuple[str, str, str]]:
    """(status, run name, rest of the line) for every run the sweep reports as finished."""
    return [m.groups() for m in FINISHED.finditer(out)]


def _ran(out: str) -> list[str]:
    return sorted(name for _, name, _ in _finished(out))


class FakeExecutor:
    """Runs no notebook: a started run ends at the next wait, with the meta.json its notebook
    would have written. ``on_wait`` is called at each wait (e.g. to send a signal)."""

    slots = 2

    def __init__(self, *args: object, on_wait=None) -> None:
        self.started: list[str] = []
        self.stopped = False
        self.on_wait = on_wait
        self._ended: list[Ended] = []

    def describe(self) -> str:
        return "fake"

    def open(self) -> None:
        pass

    def start(self, run, job, lock: int) -> None:
        self.started.append(run.name)
        assert _locked(run.out_dir / ".run.lock"), "a run went on with its folder unlocked"
        meta = {"inputs_hash": run.inputs_hash, "config": config_to_dict(run.cfg)}
        (run.out_dir / "meta.json").write_text(json.dumps(meta))
        self._ended.append(Ended(run, 0, 0.5))

    def wait(self, timeout: float) -> list[Ended]:
        if self.on_wait is not None:
            self.on_wait()
        ended, self._ended = self._ended, []
        return ended

    def stop(self) -> None:
        self.stopped = True

    def close(self) -> None:
        pass


def _locked(path: Path) -> bool:
    """Whether another open file holds an flock on ``path``."""
    with open(path) as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(fh, fcntl.LOCK_UN)
        return False


def _fake_sweep(tmp: Path, executor: FakeExecutor | None = None, **kw: object
                ) -> tuple[int, str, FakeExecutor]:
    """run_sweep on the tiny profile with a :class:`FakeExecutor`: (exit code, output, it)."""
    import io

    executor = executor or FakeExecutor()
    out = io.StringIO()
    rc = run_sweep(profile="tiny", root=tmp, notebooks=NOTEBOOKS, out=out, executor=executor,
                   **kw)
    return rc, out.getvalue(), executor


# ---------------------------------------------------------------- processes, by pid


def _proc(pid: int) -> tuple[int, int, str, str] | None:
    """(parent pid, process group, command line, working directory) of a live process."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        fields = stat[stat.rindex(")") + 2:].split()
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(
            errors="replace")
        cwd = os.readlink(f"/proc/{pid}/cwd")
    except (OSError, ValueError):
        return None
    return int(fields[1]), int(fields[2]), cmd, cwd


def _table() -> dict[int, tuple[int, int, str, str]]:
    procs = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (info := _proc(int(entry.name))) is not None:
            procs[int(entry.name)] = info
    return procs


def _ours(group: int | None, folder: Path) -> set[int]:
    """Processes of process group ``group``, their descendants, and any process whose
    command line or working directory lies in ``folder`` (orphans of a killed worker)."""
    procs = _table()
    mine = {pid for pid, (_, pgid, cmd, cwd) in procs.items()
            if pgid == group or str(folder) in cmd or cwd.startswith(str(folder))}
    grew = True
    while grew:
        more = {pid for pid, (ppid, *_) in procs.items() if ppid in mine} - mine
        mine |= more
        grew = bool(more)
    return mine - {os.getpid()}


def _alive(pids: set[int]) -> set[int]:
    def zombie(pid: int) -> bool:
        try:
            stat = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            return True
        return stat[stat.rindex(")") + 2] == "Z"

    return {pid for pid in pids if not zombie(pid)}


# ---------------------------------------------------------------- fast: no notebook runs


def test_profiles_by_name_or_path(tmp_path: Path):
    _tree(tmp_path, {}, "episodes: 3\nseeds: [0, 1]\n")
    assert load_profile("tiny", tmp_path / "params") == ("tiny", {"episodes": 3, "seeds": [0, 1]})
    assert load_profile(str(tmp_path / "params/profiles/tiny.yaml"))[0] == "tiny"
    with pytest.raises(ConfigError, match="no such profile 'huge'"):
        load_profile("huge", tmp_path / "params")
    for text, match in [("gamma: 0.5\n", "'gamma': a profile may only override budget"),
                        ("seeds: []\n", "'seeds'"), ("episodes: 0\n", "'episodes'"),
                        ("- 1\n", "expected a mapping")]:
        (tmp_path / "bad.yaml").write_text(text)
        with pytest.raises(ConfigError, match=match):
            load_profile(str(tmp_path / "bad.yaml"))


def test_out_dirs_mirror_the_params_tree(tmp_path: Path):
    name = "dqn/cartpole/type1-softmax-t1-lr1e-4"
    assert run_dir(name, FULL_PROFILE, tmp_path) == tmp_path / "runs" / name
    assert run_dir(name, "smoke", tmp_path) == tmp_path / "profiles/smoke/runs" / name


def _copy_lib(tmp_path: Path, *names: str) -> list[Path]:
    lib = ROOT / "lib" / "rlstudy"
    out = []
    for name in names:
        d = tmp_path / name / "rlstudy"
        shutil.copytree(lib, d, ignore=shutil.ignore_patterns("__pycache__"))
        out.append(d)
    return out


def test_library_digest_is_the_code_not_the_bytes(tmp_path: Path):
    lib = ROOT / "lib" / "rlstudy"
    a, b = _copy_lib(tmp_path, "a", "elsewhere")
    for alg in ("dqn", "reinforce"):
        assert library_digest(alg, a) == library_digest(alg, b) == library_digest(alg, lib)
    (a / "report" / "claims.py").write_text("# the report changed\n")  # cannot change a run
    (a / "plots.py").write_text("# the plots changed\n")
    train = (a / "train.py").read_text()
    edited = train.replace('"""``train(cfg)``:', '"""``train(cfg)`` (reworded):', 1)
    edited = edited.replace("    def", "    # a new comment\n    def", 1) + "\n# trailing\n"
    assert edited != train
    (a / "train.py").write_text(edited)  # docstring, comment and blank-line edits only
    for alg in ("dqn", "reinforce"):
        assert library_digest(alg, a) == library_digest(alg, b)
    dqn = a / "agents" / "dqn.py"  # a move that keeps the module name rlstudy.agents.dqn
    (a / "agents" / "dqn").mkdir()
    dqn.rename(a / "agents" / "dqn" / "__init__.py")
    assert module_file("rlstudy.agents.dqn", a) == a / "agents" / "dqn" / "__init__.py"
    assert library_digest("dqn", a) == library_digest("dqn", b)
    (a / "train.py").write_text(edited.replace("EVAL_SEED_OFFSET = 1_000_003",
                                               "EVAL_SEED_OFFSET = 1_000_004"))
    for alg in ("dqn", "reinforce"):  # shared code: every algorithm's runs go stale
        assert library_digest(alg, a) != library_digest(alg, b)
        changed = module_digests(alg, a).items() ^ module_digests(alg, b).items()
        assert {name for name, _ in changed} == {"rlstudy.train"}


def test_the_key_is_per_algorithm(tmp_path: Path):
    """An edit of the REINFORCE agent stales REINFORCE runs only, and the reverse."""
    a, b = _copy_lib(tmp_path, "a", "b")
    agent = a / "agents" / "reinforce.py"
    agent.write_text(agent.read_text().replace("eps: float = 1e-8", "eps: float = 1e-7"))
    assert library_digest("reinforce", a) != library_digest("reinforce", b)
    assert library_digest("dqn", a) == library_digest("dqn", b)
    agent = a / "agents" / "dqn.py"
    source = agent.read_text()
    assert "import torch\n" in source
    agent.write_text(source + "\nSOMETHING = 1\n")
    assert library_digest("dqn", a) != library_digest("dqn", b)
    # config.py is not hashed: a new field enters through the resolved config instead
    (a / "config.py").write_text((a / "config.py").read_text() + "\nNEW = 2\n")
    assert "rlstudy.config" in NOT_HASHED
    assert all("rlstudy.config" not in algorithm_modules(alg) for alg in ("dqn", "reinforce"))


def test_a_new_module_that_training_imports_enters_the_key(tmp_path: Path):
    """The key's modules come from the imports: nothing to list by hand, nothing forgotten."""
    (a,) = _copy_lib(tmp_path, "a")
    before = library_digest("reinforce", a)
    assert "rlstudy.helper" not in algorithm_modules("reinforce", a)
    (a / "helper.py").write_text("def scale(x):\n    return 2 * x\n")
    agent = a / "agents" / "reinforce.py"
    agent.write_text(agent.read_text().replace("import torch\n",
                                               "import torch\n\nfrom rlstudy import helper\n", 1))
    assert "rlstudy.helper" in algorithm_modules("reinforce", a)
    assert "rlstudy.helper" not in algorithm_modules("dqn", a)
    with_helper = library_digest("reinforce", a)
    assert with_helper != before
    (a / "helper.py").write_text("def scale(x):\n    return 3 * x\n")  # the new module's code
    assert library_digest("reinforce", a) != with_helper


def test_the_key_reaches_every_module_training_loads(tmp_path: Path):
    """What a run notebook's process imports (rlstudy, runfiles; it trains and writes the run's
    files), less the modules named NOT_HASHED (each with why), is exactly the key's modules."""
    code = ("import sys, json, rlstudy\n"
            "from rlstudy.config import make_config\n"
            "from rlstudy.runfiles import notebook_config, run_summary, write_run\n"
            "cfg = make_config({{'algorithm': '{alg}', 'env': 'CartPole-v1', 'episodes': 2,"
            " 'seeds': [0], 'eval_episodes': 1}})\n"
            "result = rlstudy.train(cfg)\n"
            "write_run(result, cfg, sys.argv[1], None, {{}})\n"
            "run_summary(result, cfg)\n"
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith('rlstudy'))))")
    assert all(len(why) > 20 for why in NOT_HASHED.values())
    for alg in ("dqn", "reinforce"):
        out = subprocess.run([sys.executable, "-c", code.format(alg=alg), str(tmp_path / alg)],
                             check=True, capture_output=True, text=True).stdout
        loaded = set(json.loads(out.splitlines()[-1])) - set(NOT_HASHED)
        assert loaded == set(algorithm_modules(alg)), (alg, loaded ^ set(algorithm_modules(alg)))
        assert {"rlstudy.results", "rlstudy.runfiles"} <= loaded  # they write the run's files


def test_code_digest_ignores_docstrings_of_every_kind():
    plain = "class A:\n    x: int = 1\n\ndef f():\n    return 2\n"
    documented = ('"""Module."""\nclass A:\n    """A class."""\n    x: int = 1\n'
                  '    """The field x."""\n\ndef f():\n    """Two."""  # comment\n    return 2\n')
    assert code_digest(plain) == code_digest(documented)
    assert code_digest(plain) != code_digest(plain.replace("return 2", "return 3"))
    assert code_digest("def f():\n    pass\n") == code_digest('def f():\n    """Only a doc."""\n')


def test_notebook_and_params_digests_ignore_noise(tmp_path: Path):
    nb = json.loads((NOTEBOOKS / "dqn.ipynb").read_text())
    nb["metadata"]["papermill"] = {"duration": 1.0}
    nb["cells"][1]["outputs"] = [{"output_type": "stream", "name": "stdout", "text": "x"}]
    (tmp_path / "dqn.ipynb").write_text(json.dumps(nb))
    assert notebook_digest(tmp_path / "dqn.ipynb") == notebook_digest(NOTEBOOKS / "dqn.ipynb")
    nb["cells"][0]["source"] = "# Another title"  # markdown: not the code
    params = next(c for c in nb["cells"] if "parameters" in c["metadata"].get("tags", []))
    params["source"] = [line.replace("= 30", "= 7") for line in params["source"]]  # defaults
    (tmp_path / "dqn.ipynb").write_text(json.dumps(nb))
    assert notebook_digest(tmp_path / "dqn.ipynb") == notebook_digest(NOTEBOOKS / "dqn.ipynb")
    params["source"] = list(params["source"]) + ["\nextra: int = 1  # a new parameter"]
    (tmp_path / "dqn.ipynb").write_text(json.dumps(nb))
    assert notebook_digest(tmp_path / "dqn.ipynb") != notebook_digest(NOTEBOOKS / "dqn.ipynb")
    params["source"] = params["source"][:-1]
    # a config field declared for papermill's sake, or one declared no more: its value
    # enters through the resolved config, not the notebook's digest
    kept = list(params["source"])
    params["source"] = [line for line in kept if "target_sync" not in line]
    (tmp_path / "dqn.ipynb").write_text(json.dumps(nb))
    assert notebook_digest(tmp_path / "dqn.ipynb") == notebook_digest(NOTEBOOKS / "dqn.ipynb")
    # but a declared field given a default that a run not setting it would train with does
    params["source"] = [line.replace('target_sync: "Optional[str]" = None',
                                     'target_sync: "Optional[str]" = "seed_episodes"')
                        for line in kept]
    (tmp_path / "dqn.ipynb").write_text(json.dumps(nb))
    assert notebook_digest(tmp_path / "dqn.ipynb") != notebook_digest(NOTEBOOKS / "dqn.ipynb")
    # a field only the other notebook declares is a parameter of this one like any other
    params["source"] = kept + ['\ncritic_trained: "Optional[bool]" = None']
    (tmp_path / "dqn.ipynb").write_text(json.dumps(nb))
    assert notebook_digest(tmp_path / "dqn.ipynb") != notebook_digest(NOTEBOOKS / "dqn.ipynb")
    params["source"] = kept
    nb["cells"][3]["source"] = "cfg = None"
    (tmp_path / "dqn.ipynb").write_text(json.dumps(nb))
    assert notebook_digest(tmp_path / "dqn.ipynb") != notebook_digest(NOTEBOOKS / "dqn.ipynb")
    (tmp_path / "a.yaml").write_text(DQN)
    (tmp_path / "b.yaml").write_text("# another comment\n" + DQN.replace(": ", ":  "))
    assert params_digest(tmp_path / "a.yaml") == params_digest(tmp_path / "b.yaml")
    (tmp_path / "b.yaml").write_text(DQN.replace("1.0e-3", "2.0e-3"))
    assert params_digest(tmp_path / "a.yaml") != params_digest(tmp_path / "b.yaml")


def test_plan_of_the_real_tree_is_longest_first():
    everything = plan(ROOT / "params", ROOT / "reports", NOTEBOOKS, FULL_PROFILE, {}, ROOT)
    assert all(r.cfg is not None and r.error is None for r in everything)
    assert all(r.source_error is None for r in everything)
    assert len({r.inputs_hash for r in everything}) == len(everything)
    runs = [r for r in everything if not r.name.startswith(("ablations/", "replica/"))
            and not study_extra(r.name)]
    extras = sorted(r.name for r in everything
                    if study_extra(r.name) and not r.name.startswith("replica/"))
    assert extras[-1] == "uniform/acrobot/random" and len(extras) == 6  # and 5 fresh-seed runs
    replica = [r for r in everything if r.name.startswith("replica/")]
    assert len(replica) == 38 and not any(r.derived for r in replica)
    # every run of the study but the uniform policy's yardstick, trained on its own seeds
    assert {r.name[len("replica/"):] for r in replica} == {
        r.name for r in everything if not r.name.startswith(("ablations/", "replica/"))
        and r.cfg.algorithm != "uniform"}
    # 27 table rows, Figure 4's two 10-seed and Figures 5-6's four 20-seed runs
    assert len(runs) == 33
    derived = {r.name: r.source.name for r in runs if r.derived}
    assert derived == {
        **{f"dqn/acrobot/type{t}-softmax-t1-lr1e-3": f"dqn/acrobot/fig4-type{t}-softmax-t1-lr1e-3"
           for t in (1, 2)},
        "reinforce/cartpole/nobaseline-h32-lr5e-3": "reinforce/cartpole/fig5-nobaseline-h32-lr5e-3",
        "reinforce/cartpole/baseline-h32-lr1e-2-clr5e-3":
            "reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3",
        "reinforce/acrobot/nobaseline-h32-lr5e-3": "reinforce/acrobot/fig6-nobaseline-h32-lr5e-3",
        "reinforce/acrobot/baseline-h32-lr1e-2-clr1e-2":
            "reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2"}
    order = [r.name for r in sorted(runs, key=lambda r: -r.cost) if not r.derived]
    assert order[:2] == sorted(n for n in order if "fig4" in n)
    kinds = ["/".join(n.split("/")[:2]) for n in order]  # 12 DQN rows train (2 derive)
    assert kinds == ["dqn/acrobot"] * 2 + ["dqn/cartpole"] * 8 + ["dqn/acrobot"] * 4 + kinds[14:]
    assert all(k.startswith("reinforce/") for k in kinds[14:]) and len(kinds) == 27


#: Runs that finished in this window were retrained on slow machines: first while three
#: engineers' tests, a browser and the sweep shared the 2-core machine, then (from 20:05) on a
#: machine whose cores ran about 7x slower than the ones that timed the rest (a 20-seed
#: Acrobot REINFORCE run: 144 s at 80cc526, 1,050 s here, same 3.1 M steps). Their wall
#: times say nothing of the cost model; retrained on a machine like the others, they count.
LOADED_FROM, LOADED_UNTIL = "2026-12-16T17:00", "2026-12-17T00:00"
#: Runs made from 24 December on trained on an AMD EPYC with AVX-512, about 3x faster than the
#: machines that timed the model (the replica's 10-seed Figure 4 runs: 16 min against the
#: model's 52): a model of one machine's speed is held to that machine's timings only.
OTHER_MACHINE_FROM = "2026-12-24T00:00"


def _committed_timings() -> list[Timing]:
    """Every trained run of the committed full profile whose algorithm the cost model knows:
    its meta.json's config and wall time (a params file not trained yet is left out)."""
    timings = []
    for r in plan(ROOT / "params", ROOT / "reports", NOTEBOOKS, FULL_PROFILE, {}, ROOT):
        known = r.cfg is not None and r.cfg.algorithm in COST_MODEL.seeds_exponent
        if not r.derived and known and (r.out_dir / "meta.json").is_file():
            meta = json.loads((r.out_dir / "meta.json").read_text())
            finished = meta.get("finished_at", "")
            if LOADED_FROM <= finished < LOADED_UNTIL or finished >= OTHER_MACHINE_FROM:
                continue
            timings.append(Timing(make_config(meta["config"]), r.variant, meta["wall_time_s"]))
    return timings


def test_the_cost_model_is_the_fit_of_the_committed_runs():
    """A re-fit on the committed runs is within 25% of every committed coefficient (a retrain
    under another load moves them by about 15%), and the fit stays about as good as the
    docstring states (14% median, 115% worst), so the model cannot drift from the data
    unnoticed."""
    timings = _committed_timings()
    # fewer while runs retrained on slow machines are left out (LOADED_FROM/UNTIL): since the
    # evening of 2026-12-16 that is every REINFORCE run, so only DQN's coefficients are held
    assert len(timings) >= 40 and sum(t.variant == "replica" for t in timings) >= 10
    fit = fit_cost_model(timings)
    # a coefficient is held to the data only where at least 3 timings of its own pin it (while
    # REINFORCE Acrobot's runs are all left out, its per-episode cost is not identified)
    runs = Counter((t.cfg.algorithm, t.cfg.env) for t in timings if t.variant is None)
    variants = Counter((t.variant, t.cfg.algorithm, t.cfg.env) for t in timings if t.variant)
    pinned = {k for k, n in runs.items() if n >= 3} | {k for k, n in variants.items() if n >= 3
                                                       and k[1:] in runs and runs[k[1:]] >= 3}
    for have, want in ((COST_MODEL.per_episode, fit.per_episode),
                       (COST_MODEL.seeds_exponent, fit.seeds_exponent),
                       (COST_MODEL.variant_factor, fit.variant_factor)):
        assert set(want) <= set(have)  # a key with no timing left is not fitted at all
        held = [k for k in want if k in pinned or k in {p[0] for p in pinned if len(p) == 2}]
        assert held and all(abs(have[k] / want[k] - 1) < 0.25 for k in held), (have, want)
    off = sorted(abs(t.wall_s / COST_MODEL.estimate(t.cfg, t.variant) - 1) for t in timings)
    assert off[len(off) // 2] < 0.2 and off[-1] < 1.5


def test_fit_cost_model_recovers_a_model_it_generated():
    cartpole = load_config(ROOT / "params/dqn/cartpole/type1-softmax-t1-lr1e-3.yaml")
    reinforce = load_config(ROOT / "params/reinforce/acrobot/nobaseline-h24-lr1e-3.yaml")
    truth = CostModel({("dqn", "CartPole-v1"): 0.5, ("reinforce", "Acrobot-v1"): 0.05},
                      {"dqn": 1.0, "reinforce": 0.8}, {("replica", "dqn", "CartPole-v1"): 2.0})
    cfgs = [cartpole, with_overrides(reinforce, seeds=(0, 1)), reinforce,
            with_overrides(reinforce, seeds=tuple(range(20)), episodes=500)]
    timings = [Timing(c, v, truth.estimate(c, v)) for c in cfgs for v in (None, "replica")
               if v is None or c.algorithm == "dqn"]
    fit = fit_cost_model(timings)
    assert fit.per_episode == pytest.approx(truth.per_episode)
    assert fit.variant_factor == pytest.approx(truth.variant_factor)
    assert fit.seeds_exponent == pytest.approx(truth.seeds_exponent)  # dqn: 5 seeds only -> 1


def test_the_cost_model_starts_what_takes_longest_first():
    """The orders the committed timings show: Figure 4's 10-seed runs (~21 min) before any
    replica DQN Acrobot row (10-14 min) and any 5-seed REINFORCE row (under 2 min); a replica
    DQN Acrobot row (its agents rarely learn: 500-step episodes) before its corrected row; a
    replica DQN CartPole row (its agents fail early: short episodes) after its corrected row."""
    runs = {r.name: r for r in plan(ROOT / "params", ROOT / "reports", NOTEBOOKS, FULL_PROFILE,
                                    {}, ROOT)}
    fig4 = [r.cost for n, r in runs.items() if n.startswith("dqn/acrobot/fig4-")]
    replica_acrobot = [r.cost for n, r in runs.items() if n.startswith("replica/dqn/acrobot/")
                       and r.cfg.table is not None]
    reinforce_rows = [r.cost for n, r in runs.items() if "reinforce/" in n and
                      r.cfg.table is not None and len(r.cfg.seeds) == 5]
    assert len(fig4) == 2 and len(replica_acrobot) == 6 and len(reinforce_rows) == 2 * 13
    assert min(fig4) > max(replica_acrobot) > max(reinforce_rows)
    for name in ("dqn/acrobot/type1-egreedy-e0.1-lr1e-3", "dqn/acrobot/type2-egreedy-e0.01-lr1e-3"):
        assert runs["replica/" + name].cost > 2 * runs[name].cost
    for name in ("dqn/cartpole/type1-egreedy-e0.1-lr1e-3", "dqn/cartpole/type2-softmax-t1-lr1e-3"):
        assert runs["replica/" + name].cost < runs[name].cost


def test_dry_run_only_and_force(tmp_path: Path, capsys):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "reinforce/cartpole/b.yaml": REINFORCE})
    rc, out = _sweep(tmp, capsys, "--dry-run", "--only", "reinforce/*")
    assert rc == 0 and "1 run: " in out and "would run reinforce/cartpole/b" in out
    assert "profiles/tiny/runs/reinforce/cartpole/b" in out and "dqn" not in out.split("\n", 1)[1]
    rc, out = _sweep(tmp, capsys, "--only", "nothing*")
    assert rc == 1


def test_a_mismatched_results_from_is_an_error(tmp_path: Path):
    bad = DERIVED.replace("1.0e-3", "5.0e-4")
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "dqn/cartpole/c.yaml": bad})
    runs = {r.name: r for r in plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny",
                                    {"episodes": 2}, tmp)}
    assert "training fields differ" in runs["dqn/cartpole/c"].source_error


REPLICA = """of: table_rows
dqn:
  aggregation_scope: batch
  time_limit_as_termination: true
reinforce:
  critic_trained: false
"""
ROW = DQN + "table: 1\nrow: 1\n"


def test_a_variant_reruns_the_table_rows_with_its_fields(tmp_path: Path, capsys):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": ROW, "dqn/cartpole/x.yaml": DQN,
                           "reinforce/cartpole/b.yaml": REINFORCE + "table: 5\nrow: 1\n",
                           "dqn/cartpole/c.yaml": DERIVED + "table: 1\nrow: 2\n",
                           "variants/replica.yaml": REPLICA})
    runs = {r.name: r for r in plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny",
                                    {"episodes": 2}, tmp)}
    assert sorted(runs) == ["dqn/cartpole/a", "dqn/cartpole/c", "dqn/cartpole/x",
                            "reinforce/cartpole/b", "replica/dqn/cartpole/a",
                            "replica/dqn/cartpole/c", "replica/reinforce/cartpole/b"]
    a, ra = runs["dqn/cartpole/a"], runs["replica/dqn/cartpole/a"]
    rc = runs["replica/dqn/cartpole/c"]
    assert ra.out_dir == tmp / "reports/profiles/tiny/runs/replica/dqn/cartpole/a"
    assert ra.params == a.params and ra.variant == "replica" and a.variant is None
    assert (ra.cfg.aggregation_scope, ra.cfg.time_limit_as_termination) == ("batch", True)
    assert (a.cfg.aggregation_scope, a.cfg.time_limit_as_termination) == ("state", False)
    assert runs["replica/reinforce/cartpole/b"].cfg.critic_trained is False
    assert runs["dqn/cartpole/c"].derived and not rc.derived  # a variant trains its own seeds
    assert ra.inputs_hash != a.inputs_hash and ra.inputs["variant"] == "replica"
    job = papermill_job(ra, "tiny", {"episodes": 2}, tmp)
    assert job.parameters["aggregation_scope"] == "batch" and job.parameters["episodes"] == 2
    assert job.params == "params/dqn/cartpole/a.yaml"
    rc_, out = _sweep(tmp, capsys, "--dry-run", "--only", "replica/*")
    assert rc_ == 0 and "3 runs" in out and "would run dqn/" not in out
    rc_, out = _sweep(tmp, capsys, "--dry-run", "--only", "a")  # a params file's stem: not replica
    assert rc_ == 0 and "1 run: " in out and "would run dqn/cartpole/a ->" in out


def test_the_confirmatory_plan_decides_which_codes_run_its_files_on_which_seeds(tmp_path):
    """A confirmatory file runs only for the codes its plan names, each on the plan's seeds
    (the replica on more seeds than ours where the plan says so), never by the variant's
    own coverage; other files are untouched."""
    plan_yaml = """runs:
- {id: dqn/cartpole/a-confirm, from: x, code: study, seeds: [100, 101]}
- {id: replica/dqn/cartpole/a-confirm, from: x, code: replica, seeds: [100, 104]}
- {id: replica/dqn/cartpole/b-confirm, from: x, code: replica, seeds: [100, 102]}
claims: []
"""
    tmp = _tree(tmp_path, {"dqn/cartpole/a-confirm.yaml": DQN.replace("[0, 1]", "[100, 101]"),
                           "dqn/cartpole/b-confirm.yaml": DQN, "dqn/cartpole/c.yaml": ROW,
                           "variants/replica.yaml": REPLICA.replace("table_rows", "study"),
                           "confirm/plan.yaml": plan_yaml})
    runs = {r.name: r for r in plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny",
                                    {"episodes": 2}, tmp)}
    assert sorted(runs) == ["dqn/cartpole/a-confirm", "dqn/cartpole/c",
                            "replica/dqn/cartpole/a-confirm", "replica/dqn/cartpole/b-confirm",
                            "replica/dqn/cartpole/c"]
    assert list(runs["dqn/cartpole/a-confirm"].cfg.seeds) == [100, 101]
    assert list(runs["replica/dqn/cartpole/a-confirm"].cfg.seeds) == [100, 101, 102, 103, 104]
    assert list(runs["replica/dqn/cartpole/b-confirm"].cfg.seeds) == [100, 101, 102]
    assert runs["replica/dqn/cartpole/b-confirm"].cfg.aggregation_scope == "batch"
    smoke = {r.name: r for r in plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny",
                                     {"episodes": 2, "seeds": [0]}, tmp)}
    assert list(smoke["replica/dqn/cartpole/b-confirm"].cfg.seeds) == [0]  # the profile's win
    for text in ("runs:\n- {id: x}\n", "runs:\n- {id: dqn-x, code: replica, seeds: [1, 2]}\n"):
        (tmp / "params/confirm/plan.yaml").write_text(text)
        with pytest.raises(ConfigError, match="malformed confirmatory plan"):
            plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny", {}, tmp)


def test_a_damaged_run_is_stale_and_named_with_how_to_restore_it(tmp_path: Path):
    """A finished, up-to-date run whose returns.csv no longer has the bytes its meta.json
    records runs again, and the plan says which file and how to restore it."""
    from rlstudy.results import file_digests

    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "dqn/cartpole/b.yaml": DQN})
    runs = {r.name: r for r in plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny",
                                    {"episodes": 2}, tmp)}
    for r in runs.values():
        r.out_dir.mkdir(parents=True)
        (r.out_dir / "returns.csv").write_text("seed,episode,return,length\n0,0,9.0,9\n")
        (r.out_dir / "meta.json").write_text(json.dumps(
            {"inputs_hash": r.inputs_hash, "files": file_digests(r.out_dir)}))
    (runs["dqn/cartpole/b"].out_dir / "returns.csv").write_text("seed,episode,return,length\n0,")
    rc, out, fake = _fake_sweep(tmp, dry_run=True)
    assert "1 up to date, 1 to run" in out
    (line,) = [x for x in out.splitlines() if "damaged" in x]
    assert line.startswith("  damaged dqn/cartpole/b: reports/profiles/tiny/runs/dqn/cartpole/b/"
                           "returns.csv differs") and "git checkout -- " in line


def test_a_study_variant_covers_the_figures_and_fresh_seeds_but_no_ablation(tmp_path: Path):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": ROW, "dqn/cartpole/fig.yaml": DQN + "figure: 4\n",
                           "dqn/cartpole/x-fresh.yaml": DQN,
                           "dqn/cartpole/c.yaml": DERIVED + "table: 1\nrow: 2\n",
                           "reinforce/cartpole/b.yaml": REINFORCE + "table: 5\nrow: 1\n",
                           "ablations/t/a.yaml": ROW,
                           "variants/replica.yaml": REPLICA.replace("table_rows", "study")
                           .split("reinforce:")[0]})
    runs = plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny", {"episodes": 2}, tmp)
    # only the algorithm the variant sets fields for, never an ablation
    assert sorted(r.name for r in runs if r.variant == "replica") == [
        "replica/dqn/cartpole/a", "replica/dqn/cartpole/c", "replica/dqn/cartpole/fig",
        "replica/dqn/cartpole/x-fresh"]
    # a derived row takes its seeds from the study's run of its source, not the variant's
    c = {r.name: r for r in runs}["dqn/cartpole/c"]
    assert c.source is not None and c.source.name == "dqn/cartpole/a" and c.source_error is None


@pytest.mark.parametrize(("text", "says"), [
    ("of: some\n", "field 'of'"), ("dqn: 3\n", "field 'dqn'"), ("ppo: {}\n", "field 'ppo'"),
    ("dqn:\n  seeds: [1]\n", "may not change"),
    ("dqn:\n  aggregation_scop: batch\n", "aggregation_scop"),
])
def test_a_bad_variant_is_one_line(tmp_path: Path, text: str, says: str):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": ROW, "variants/v.yaml": text})
    try:
        runs = plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny", {}, tmp)
    except ConfigError as err:
        message = str(err)
    else:
        message = {r.name: r for r in runs}["v/dqn/cartpole/a"].error
    assert says in message and "\n" not in message and "v.yaml" in message


BAD = DQN.replace("learning_rate", "learning_rat")


def test_invalid_params_files_are_listed_at_once_and_never_started(tmp_path: Path):
    tmp = _tree(tmp_path, {"reinforce/cartpole/b.yaml": REINFORCE, "dqn/cartpole/bad.yaml": BAD,
                           "dqn/cartpole/c.yaml": DERIVED.replace("a.yaml", "gone.yaml"),
                           "dqn/cartpole/r.yaml": ROW,
                           "variants/v.yaml": "of: table_rows\ndqn:\n  aggregation_scop: batch\n"})
    runs = tmp / "reports/profiles/tiny/runs"
    rc, out, fake = _fake_sweep(tmp, dry_run=True)
    lines = out.splitlines()
    assert rc == 1 and "5 runs: 0 up to date, 2 to run, 3 invalid, fake" in lines[0], out
    invalid = {ln.split(":", 1)[0]: ln for ln in lines if ln.startswith("  invalid ")}
    assert sorted(invalid) == ["  invalid dqn/cartpole/bad", "  invalid dqn/cartpole/c",
                               "  invalid v/dqn/cartpole/r"]
    assert "field 'learning_rat': unknown field" in invalid["  invalid dqn/cartpole/bad"]
    assert "results_from 'params/dqn/cartpole/gone.yaml'" in invalid["  invalid dqn/cartpole/c"]
    assert "aggregation_scop" in invalid["  invalid v/dqn/cartpole/r"]
    assert sorted(re.findall(r"would run (\S+)", out)) == ["dqn/cartpole/r", "reinforce/cartpole/b"]
    assert fake.started == [] and not (tmp / "reports/profiles").exists()

    rc, out, fake = _fake_sweep(tmp)
    assert rc == 1, out
    assert sorted(fake.started) == ["dqn/cartpole/r", "reinforce/cartpole/b"]
    lines = out.splitlines()
    first_done = next(i for i, ln in enumerate(lines) if ln.startswith("done"))
    assert ([ln for ln in lines[:first_done] if ln.startswith("  invalid ")]
            == list(invalid.values()))
    assert "total: 2 done, 0 failed, 3 invalid, 0 up to date" in out
    tail = out.split("3 invalid params files, not run:\n", 1)[1]
    assert "  dqn/cartpole/bad: " in tail and "unknown field" in tail
    for name in ("dqn/cartpole/bad", "dqn/cartpole/c", "v/dqn/cartpole/r"):
        assert not (runs / name).exists(), name  # no run.ipynb, run.log or lock left behind
    assert (runs / "reinforce/cartpole/b/meta.json").is_file()


def test_progress_columns_fit_the_longest_run_name(tmp_path: Path):
    long = "reinforce/cartpole/baseline-h32-lr1e-2-clr5e-3-with-a-longer-name"
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, f"{long}.yaml": REINFORCE,
                           "variants/replica.yaml": "of: all\n"})
    rc, out, _ = _fake_sweep(tmp)
    assert rc == 0, out
    done = [ln for ln in out.splitlines() if ln.startswith("done")]
    assert len(done) == 4 and any(f"replica/{long} " in ln for ln in done)
    assert len({ln.index(" s  ") for ln in done}) == 1, "\n".join(done)


def test_a_run_folder_another_process_writes_is_skipped(tmp_path: Path):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "reinforce/cartpole/b.yaml": REINFORCE})
    runs = tmp / "reports/profiles/tiny/runs"
    busy = runs / "dqn/cartpole/a"
    busy.mkdir(parents=True)
    (busy / "meta.json").write_text("{}")
    with open(busy / ".run.lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)  # as if the papermill of a killed sweep still ran
        rc, out, fake = _fake_sweep(tmp)
    assert rc == 1 and fake.started == ["reinforce/cartpole/b"], out
    (line,) = [ln for ln in out.splitlines() if ln.startswith("SKIPPED")]
    assert "dqn/cartpole/a" in line and "another process is writing" in line
    assert (busy / "meta.json").read_text() == "{}"  # its folder is left alone
    assert "total: 1 done, 1 failed" in out
    assert not _locked(busy / ".run.lock") and not _locked(runs / "reinforce/cartpole/b/.run.lock")
    ignored = subprocess.run(["git", "check-ignore", "-q", "reports/runs/dqn/cartpole/x/.run.lock"],
                             cwd=ROOT)
    assert ignored.returncode == 0, "the run lock is not git-ignored"


@pytest.mark.parametrize(("sig", "code", "says"), [(signal.SIGTERM, 143, "terminated"),
                                                   (signal.SIGINT, 130, "interrupted")])
def test_sigterm_exits_143_and_ctrl_c_130(tmp_path: Path, capsys, monkeypatch, sig, code, says):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "reinforce/cartpole/b.yaml": REINFORCE})
    executors: list[FakeExecutor] = []

    def signalled() -> None:
        os.kill(os.getpid(), sig)
        time.sleep(5)  # the signal's exception ends this
        raise AssertionError(f"{sig!r} did not interrupt the sweep")

    def local(*args: object) -> FakeExecutor:
        executors.append(FakeExecutor(on_wait=signalled))
        return executors[-1]

    monkeypatch.setattr(rlstudy.sweep.command, "LocalExecutor", local)
    before = signal.getsignal(signal.SIGTERM)
    # Ctrl-C as a terminal delivers it: a shell that starts pytest in the background (`&`)
    # leaves SIGINT ignored, which would make this test depend on how it was started
    before_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        rc = main(["sweep", "--root", str(tmp), "--notebooks", str(NOTEBOOKS), "--profile",
                   "tiny"])
    finally:
        signal.signal(signal.SIGINT, before_int)
    assert rc == code and capsys.readouterr().err == f"{says}\n"
    assert executors[0].stopped and sorted(executors[0].started) == ["dqn/cartpole/a",
                                                                     "reinforce/cartpole/b"]
    assert not list(tmp.rglob("meta.json"))  # both were going: neither is done
    assert signal.getsignal(signal.SIGTERM) == before


def test_a_closed_pipe_ends_the_sweep_without_a_traceback(tmp_path: Path):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN})
    read, write = os.pipe()
    os.close(read)  # `| head` that has gone already
    try:
        proc = subprocess.run([sys.executable, "-m", "rlstudy", "sweep", "--root", str(tmp),
                               "--notebooks", str(NOTEBOOKS), "--profile", "tiny", "--dry-run"],
                              stdout=write, stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(write)
    assert (proc.returncode, proc.stderr) == (141, "")


def test_the_sweep_package_imports_only_down_and_no_private_names():
    order = ["hashing", "cost", "plan", "jobs", "local", "ray", "execute", "command"]
    folder = ROOT / "lib/rlstudy/sweep"
    assert sorted(p.stem for p in folder.glob("*.py")) == sorted(order + ["__init__"])
    assert not (ROOT / "lib/rlstudy/sweep.py").exists()
    assert not (ROOT / "lib/rlstudy/ray_executor.py").exists()
    for i, name in enumerate(order):
        tree = ast.parse((folder / f"{name}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("rlstudy"):
                module = node.module or ""
                assert not module.startswith("rlstudy.report"), (name, module)
                if module.startswith("rlstudy.sweep."):
                    assert order.index(module.split(".")[2]) < i, (name, module)  # down only
                assert not any(a.name.startswith("_") for a in node.names), (name, module)
            if isinstance(node, ast.Import):
                assert not any(a.name.startswith(("rlstudy.sweep", "rlstudy.report"))
                               for a in node.names), (name, "import")


# ---------------------------------------------------------------- slow: real papermill runs


@pytest.mark.slow
def test_cache_lifecycle(tmp_path: Path, capsys):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "reinforce/cartpole/b.yaml": REINFORCE,
                           "dqn/cartpole/c.yaml": DERIVED})
    runs = tmp / "reports" / "profiles" / "tiny" / "runs"
    rc, out = _sweep(tmp, capsys, "--jobs", "2")
    assert rc == 0, out
    assert _ran(out) == ["dqn/cartpole/a", "dqn/cartpole/c", "reinforce/cartpole/b"]
    assert "regret" in out and "total: 3 done, 0 failed" in out
    for name in ("dqn/cartpole/a", "reinforce/cartpole/b"):
        for f in ("run.ipynb", "run.log", "returns.csv", "meta.json", "curve.png"):
            assert (runs / name / f).is_file(), (name, f)
    a = pd.read_csv(runs / "dqn/cartpole/a/returns.csv")
    c = pd.read_csv(runs / "dqn/cartpole/c/returns.csv")
    assert len(a) == 4 and sorted(c["seed"].unique()) == [1]
    pd.testing.assert_frame_equal(c, a[a["seed"] == 1].reset_index(drop=True))
    meta_c = json.loads((runs / "dqn/cartpole/c/meta.json").read_text())
    meta_a = json.loads((runs / "dqn/cartpole/a/meta.json").read_text())
    assert meta_c["results_from"]["params_file"] == "params/dqn/cartpole/a.yaml"
    assert meta_c["results_from"]["inputs_hash"] == meta_a["inputs_hash"]
    assert meta_c["seeds"] == [1] and meta_a["profile"] == "tiny"
    assert meta_a["params_file"] == "params/dqn/cartpole/a.yaml"

    stamps = {p: p.stat().st_mtime_ns for p in runs.rglob("meta.json")}
    rc, out = _sweep(tmp, capsys)  # nothing changed: nothing runs
    assert rc == 0 and _ran(out) == [] and "3 up to date, 0 to run" in out
    assert stamps == {p: p.stat().st_mtime_ns for p in runs.rglob("meta.json")}

    b = tmp / "params/reinforce/cartpole/b.yaml"  # a changed params file: only that run
    b.write_text(b.read_text().replace("1.0e-2", "5.0e-3"))
    (runs / "dqn/cartpole/a/meta.json").unlink()  # a run killed before meta.json: redone
    (runs / "dqn/cartpole/a/returns.csv").write_text("half a file")
    rc, out = _sweep(tmp, capsys)
    assert rc == 0, out
    assert _ran(out) == ["dqn/cartpole/a", "reinforce/cartpole/b"]
    pd.testing.assert_frame_equal(pd.read_csv(runs / "dqn/cartpole/a/returns.csv"), a)


@pytest.mark.slow
def test_a_bad_params_file_fails_alone(tmp_path: Path, capsys):
    """Found before anything starts: listed at once, never run, no debris; the rest runs."""
    tmp = _tree(tmp_path, {"reinforce/cartpole/b.yaml": REINFORCE, "dqn/cartpole/bad.yaml": BAD})
    rc, out = _sweep(tmp, capsys)
    assert rc == 1, out
    assert _ran(out) == ["reinforce/cartpole/b"]
    assert "1 to run, 1 invalid" in out.splitlines()[0]
    said = out.index("  invalid dqn/cartpole/bad: ")
    assert said < out.index("done ") and "field 'learning_rat': unknown field" in out[said:]
    assert "total: 1 done, 0 failed, 1 invalid" in out
    tail = out.split("1 invalid params file, not run:", 1)[1]
    assert "dqn/cartpole/bad: " in tail and "did you mean 'learning_rate'?" in tail
    assert not (tmp / "reports/profiles/tiny/runs/dqn/cartpole/bad").exists()
    assert (tmp / "reports/profiles/tiny/runs/reinforce/cartpole/b/meta.json").is_file()


@pytest.mark.slow
def test_a_variant_run_trains_through_its_notebook_and_is_cached(tmp_path: Path, capsys):
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": ROW, "variants/replica.yaml": REPLICA})
    rc, out = _sweep(tmp, capsys)
    assert rc == 0, out
    assert _ran(out) == ["dqn/cartpole/a", "replica/dqn/cartpole/a"]
    meta = json.loads((tmp / "reports/profiles/tiny/runs/replica/dqn/cartpole/a/meta.json"
                       ).read_text())
    assert meta["config"]["aggregation_scope"] == "batch" and meta["config"]["episodes"] == 2
    assert meta["params_file"] == "params/dqn/cartpole/a.yaml"
    runs_root = tmp / "reports/profiles/tiny/runs"  # the report side finds it as the replica's
    store = load_runs(runs_root)
    assert sorted(store.runs.index) == ["dqn/cartpole/a", "replica/dqn/cartpole/a"]
    assert not store.skipped and store.series("replica/dqn/cartpole/a") == "replica"
    assert store.series("dqn/cartpole/a") is None and study_runs(store) == ["dqn/cartpole/a"]
    assert list(table_runs(store, 1, "replica").index) == ["replica/dqn/cartpole/a"]
    returns = pd.read_csv(runs_root / "replica/dqn/cartpole/a/returns.csv")
    by_hand = (500.0 - returns["return"]).groupby(returns["seed"]).sum().sort_index()
    assert len(by_hand) == 2
    np.testing.assert_allclose(store.seed_regrets("replica/dqn/cartpole/a"), by_hand.to_numpy())
    assert store.runs.loc["replica/dqn/cartpole/a", "regret_mean"] == pytest.approx(
        by_hand.mean())
    rc, out = _sweep(tmp, capsys)
    assert rc == 0 and "2 up to date, 0 to run" in out
    (tmp / "params/variants/replica.yaml").write_text(REPLICA.replace("batch", "state"))
    rc, out = _sweep(tmp, capsys)  # the variant changed: only its run is stale
    assert rc == 0 and _ran(out) == ["replica/dqn/cartpole/a"]


def test_a_profile_without_overrides_trains_the_file_as_written(tmp_path: Path, capsys):
    """The notebooks' quick defaults (30 episodes, seeds [0, 1]) must never leak into a run."""
    as_written = REINFORCE.replace("seeds: [0, 1]", "seeds: [2]\nepisodes: 3")
    tmp = _tree(tmp_path, {"reinforce/cartpole/w.yaml": as_written}, profile="{}\n")
    rc, out = _sweep(tmp, capsys)
    assert rc == 0, out
    returns = pd.read_csv(tmp / "reports/profiles/tiny/runs/reinforce/cartpole/w/returns.csv")
    assert sorted(returns["seed"].unique()) == [2]
    assert sorted(returns["episode"].unique()) == [0, 1, 2]


def test_a_second_sweep_of_the_same_profile_is_refused(tmp_path: Path, capsys):
    tmp = _tree(tmp_path, {"reinforce/cartpole/b.yaml": REINFORCE})
    lock = tmp / "reports" / ".sweep-tiny.lock"
    lock.parent.mkdir(parents=True)
    with open(lock, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)  # as if another sweep were running
        rc, out = _sweep(tmp, capsys)
    assert rc == 2 and "another sweep of profile tiny is running" in out
    assert "sweep: profile" not in out and "to run" not in out  # refused before its plan
    assert not (tmp / "reports/profiles/tiny/runs/reinforce/cartpole/b/meta.json").exists()


def test_papermill_processes_run_every_math_library_on_one_thread():
    env = papermill_env()
    for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        assert env[name] == "1", name


def _kernel_of(sweep: subprocess.Popen, folder: Path, timeout: float = 180) -> int:
    """The pid of the kernel that the sweep's papermill started, once it is up."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and sweep.poll() is None:
        procs = _table()
        for pid in _ours(None, folder):
            if pid in procs and "ipykernel_launcher" in procs[pid][2]:
                return pid
        time.sleep(0.2)
    raise AssertionError(f"no kernel within {timeout} s (sweep exit code {sweep.poll()})")


@pytest.mark.slow
def test_a_killed_sweep_leaves_no_papermill_or_kernel(tmp_path: Path):
    """kill -9 of the sweep: its papermill dies at once (PR_SET_PDEATHSIG), the kernel after
    it; while papermill lived it held the run folder's lock, now free."""
    tmp = _tree(tmp_path, {"reinforce/cartpole/long.yaml": REINFORCE},
                profile="episodes: 100000\n")
    lock = tmp / "reports/profiles/tiny/runs/reinforce/cartpole/long/.run.lock"
    sweep = subprocess.Popen([sys.executable, "-m", "rlstudy", "sweep", "--root", str(tmp),
                              "--notebooks", str(NOTEBOOKS), "--profile", "tiny"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        kernel = _kernel_of(sweep, tmp)
        time.sleep(3)  # the kernel is up and training
        ours = _alive(_ours(None, tmp)) - {sweep.pid}
        procs = _table()
        papermill = [pid for pid in ours if "papermill" in procs.get(pid, (0, 0, "", ""))[2]]
        assert len(papermill) == 1 and kernel in ours, (papermill, ours)
        held = {os.path.realpath(f) for f in Path(f"/proc/{papermill[0]}/fd").iterdir()}
        assert str(lock) in held, "papermill does not hold its run folder's lock"
        os.kill(sweep.pid, signal.SIGKILL)
        sweep.wait(timeout=10)
        deadline = time.monotonic() + 10
        while _alive(ours) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not _alive(ours), f"left running: {sorted(_alive(ours))}"
        assert not _alive(_ours(None, tmp) - {os.getpid()})
        assert not _locked(lock)
    finally:
        for pid in _alive(_ours(None, tmp)):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        sweep.kill()
        sweep.wait()


def test_the_environment_enters_the_key_by_the_installed_versions_training_imports(
        monkeypatch):
    """The key holds what is installed (a CUDA wheel, ``pip -U``, another Python stale every
    run), of the packages the run's code imports: a report-only package stales nothing."""
    import importlib.metadata

    from rlstudy.sweep import hashing

    names = dict(hashing.installed_versions("dqn"))
    assert {"torch", "numpy", "gymnasium", "python"} <= set(names)
    assert "statsmodels" not in names and names["python"].count(".") == 1
    assert names["torch"] == importlib.metadata.version("torch")
    before = {a: hashing.environment_digest(a) for a in ("dqn", "reinforce")}
    real = importlib.metadata.version

    def fake(dist: str) -> str:
        return {"torch": "2.13.0+cu126", "statsmodels": "0.1"}.get(dist, real(dist))

    monkeypatch.setattr(importlib.metadata, "version", fake)
    assert all(hashing.environment_digest(a) != before[a] for a in before)
    monkeypatch.setattr(importlib.metadata, "version",
                        lambda d: "0.1" if d == "statsmodels" else real(d))
    assert {a: hashing.environment_digest(a) for a in before} == before
    monkeypatch.setattr(hashing.sys, "version_info", (3, 12, 0))
    assert all(hashing.environment_digest(a) != before[a] for a in before)


def test_a_sweep_refuses_to_start_while_an_installed_version_is_not_its_pin(tmp_path: Path):
    from rlstudy.sweep.hashing import pin_mismatch

    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN})
    env = tmp / "environment.txt"
    assert pin_mismatch(env) is None  # today's pins, installed (a local label such as +cpu aside)
    env.write_text(env.read_text().replace("pandas==", "pandas==1.0.0\n# was pandas==", 1))
    why = pin_mismatch(env)
    assert why is not None and "pandas is pinned at 1.0.0 but" in why and "\n" not in why
    rc, out, fake = _fake_sweep(tmp, dry_run=True)
    assert rc == 2 and out.startswith("error: ") and "pandas" in out and fake.started == []
    assert "\n" not in out.strip()
    env.write_text("ruff==0.0.1\npytest==1.0\n")  # a linter's or the tests' pins: not checked
    assert pin_mismatch(env) is None
    env.write_text('torch==9.9.9 ; sys_platform == "linux"\n')  # a marker is not the version
    assert "torch is pinned at 9.9.9 but" in (pin_mismatch(env) or "")


def test_the_device_enters_the_key_resolved(tmp_path: Path, monkeypatch):
    """'auto' is hashed as what it resolves to here: the same run on a GPU machine is stale."""
    from rlstudy.sweep import hashing

    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN})
    (run,) = plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny", {}, tmp)
    assert run.cfg.device == "auto" and run.inputs["device"] == "cpu"
    import torch

    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    assert hashing.resolved_device("auto") == "cuda" and hashing.resolved_device("cpu") == "cpu"
    (gpu,) = plan(tmp / "params", tmp / "reports", NOTEBOOKS, "tiny", {}, tmp)
    assert gpu.inputs["device"] == "cuda" and gpu.inputs_hash != run.inputs_hash


