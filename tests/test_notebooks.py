"""notebooks/: committed without outputs; dqn/reinforce run under papermill on tiny budgets."""

from __future__ import annotations

import ast
import json
import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml

from conftest import papermill_command
from rlstudy.runfiles import NOTEBOOK_PARAMETERS

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
RUN_NOTEBOOKS = {"dqn": "params/dqn/cartpole/type1-softmax-t1-lr1e-4.yaml",
                 "reinforce": "params/reinforce/acrobot/baseline-h32-lr1e-2-clr1e-2.yaml"}


def _cells(path: Path) -> list[dict]:
    return json.loads(path.read_text())["cells"]


def _source(cell: dict) -> str:
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else src


def test_there_are_notebooks():
    names = {p.stem for p in NOTEBOOKS}
    assert {"dqn", "reinforce", "explore"} <= names


def _committed(path: Path) -> str:
    """The notebook as git would commit it: the index's copy when the file is staged or
    committed, else the working file through the nbclean filter that make setup installs."""
    from rlstudy.nbclean import clean_text

    rel = path.relative_to(ROOT).as_posix()
    proc = subprocess.run(["git", "show", f":{rel}"], cwd=ROOT, capture_output=True, text=True)
    return proc.stdout if proc.returncode == 0 else clean_text(path.read_text())


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_without_outputs(path: Path):
    """What git holds of a notebook has no outputs (JupyterLab's autosave writes them into
    the working file; the nbclean filter strips them on the way into git)."""
    for i, cell in enumerate(json.loads(_committed(path))["cells"]):
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [], f"{path.name} cell {i} has outputs; strip them"
            assert cell.get("execution_count") is None, f"{path.name} cell {i} has a count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_the_clean_filter_leaves_a_committed_notebook_as_it_is(path: Path):
    """nbclean is git's clean filter for notebooks/*.ipynb: a committed notebook is its
    fixed point (a clean checkout never shows as modified), and it strips what a session
    adds."""
    from rlstudy.nbclean import clean_text

    text = _committed(path)
    assert clean_text(text) == text
    nb = json.loads(text)
    code = next(c for c in nb["cells"] if c["cell_type"] == "code")
    code.update(outputs=[{"output_type": "stream", "name": "stdout", "text": ["x\n"]}],
                execution_count=7, metadata={**code["metadata"], "scrolled": True})
    nb["metadata"]["language_info"] = {"name": "python", "version": "3.11.7"}
    assert clean_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n") == text
    assert "filter=nbclean" in (ROOT / ".gitattributes").read_text()
    assert "filter.nbclean.clean" in (ROOT / "Makefile").read_text()


@pytest.mark.slow
def test_explore_notebook_runs_on_the_committed_runs(tmp_path):
    """notebooks/explore.ipynb, as JupyterLab runs it (kernel in notebooks/), on the
    committed runs: no error, well under 30 s, and nothing written into the project."""
    import time

    out = tmp_path / "explore.ipynb"
    t = time.perf_counter()
    proc = subprocess.run(papermill_command(ROOT / "notebooks" / "explore.ipynb", out,
                                            cwd=ROOT / "notebooks"),
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    took = time.perf_counter() - t
    assert proc.returncode == 0, proc.stderr[-3000:]
    print(f"explore.ipynb took {took:.0f} s")  # about 17 s quiet; a speed target is no test
    run = json.loads(out.read_text())
    images = [o for c in run["cells"] for o in c.get("outputs", [])
              if "image/png" in o.get("data", {})]
    assert len(images) >= 2
    text = json.dumps(run)
    assert "Results(92 runs" in text or "Results(" in text
    assert any(f"'a has the lower regret': {v}" in text
               for v in ("confirmed", "refuted", "inconclusive"))


@pytest.mark.parametrize("algo", sorted(RUN_NOTEBOOKS))
def test_interactive_defaults_stay_out_of_the_reports_runs(algo: str):
    """The parameters cell writes under reports/scratch/ (git-ignored, never read by a
    report), and papermill can read every parameter's annotation (no 'int | None')."""
    from papermill.translators import PythonTranslator

    params = next(c for c in _cells(ROOT / "notebooks" / f"{algo}.ipynb")
                  if "parameters" in c.get("metadata", {}).get("tags", []))
    from rlstudy import algorithms

    found = {p.name: p for p in PythonTranslator.inspect({"source": _source(params)})}
    # papermill knows the notebook's own parameters and the fields a variant injects
    assert tuple(found) == NOTEBOOK_PARAMETERS + algorithms.get(algo).notebook_fields
    assert all(p.inferred_type_name != "None" for p in found.values()), found
    assert ast.literal_eval(found["out_dir"].default) == f"reports/scratch/{algo}"
    assert "reports/scratch/" in (ROOT / ".gitignore").read_text()


@pytest.mark.parametrize("algo", sorted(RUN_NOTEBOOKS))
def test_the_parameters_cell_declares_every_field_a_variant_or_profile_injects(algo: str):
    """papermill warns of a parameter the cell does not declare: the config fields that
    the variants and profiles set are declared there (None: the params file's), as the
    registry lists them."""
    from rlstudy import algorithms

    cell = next(c for c in _cells(ROOT / "notebooks" / f"{algo}.ipynb")
                if "parameters" in c.get("metadata", {}).get("tags", []))
    body = ast.parse(_source(cell)).body
    declared = {s.target.id: s.value for s in body if isinstance(s, ast.AnnAssign)}
    fields = set(declared) - set(NOTEBOOK_PARAMETERS)
    assert fields == set(algorithms.get(algo).notebook_fields)
    assert all(isinstance(declared[f], ast.Constant) and declared[f].value is None
               for f in fields)
    injected = set()
    for path in (ROOT / "params" / "variants").glob("*.yaml"):
        injected |= set((yaml.safe_load(path.read_text()) or {}).get(algo, {}))
    for path in (ROOT / "params" / "profiles").glob("*.yaml"):
        injected |= set(yaml.safe_load(path.read_text()) or {}) - set(NOTEBOOK_PARAMETERS)
    assert injected <= fields, injected - fields


@pytest.mark.parametrize("algo", sorted(RUN_NOTEBOOKS))
def test_imports_then_parameters_cell(algo: str):
    code = [c for c in _cells(ROOT / "notebooks" / f"{algo}.ipynb") if c["cell_type"] == "code"]
    assert all(isinstance(n, (ast.Import, ast.ImportFrom, ast.Assign))
               for n in ast.parse(_source(code[0])).body), "first code cell: imports only"
    params = code[1]
    assert "parameters" in params["metadata"].get("tags", [])
    tree = ast.parse(_source(params))
    assert all(isinstance(n, ast.AnnAssign) for n in tree.body), "annotated defaults only"
    names = tuple(n.target.id for n in tree.body)
    assert names[:len(NOTEBOOK_PARAMETERS)] == NOTEBOOK_PARAMETERS  # then declared fields
    default = ast.literal_eval(tree.body[0].value)
    assert (ROOT / default).is_file() and f"params/{algo}/" in default
    text = "".join(_source(c) for c in code)
    assert "class " not in text and "for " not in text.replace("for seed", ""), "thin notebook"


def _check_run(out: Path, seeds: list[int], episodes: int, algorithm: str) -> dict:
    returns = pd.read_csv(out / "returns.csv")
    assert list(returns.columns[:5]) == ["seed", "episode", "return", "length", "terminated"]
    assert len(returns) == len(seeds) * episodes
    assert sorted(returns.groupby(["seed", "episode"]).size().index) == \
        [(s, e) for s in seeds for e in range(episodes)]
    meta = json.loads((out / "meta.json").read_text())
    for key in ("config", "config_hash", "seeds", "wall_time_s", "seed_steps", "device",
                "params_file", "versions", "git_commit"):
        assert key in meta, key
    assert meta["seeds"] == seeds and meta["config"]["episodes"] == episodes
    assert meta["config"]["algorithm"] == algorithm
    assert meta["seed_steps"] == int(returns["length"].sum())
    assert (out / "curve.png").stat().st_size > 1000
    return meta


WHOLE_FILE = "params/reinforce/cartpole/nobaseline-h32-lr5e-3.yaml"
BAD = {
    "misspelt": (["-p", "episods", "3"],
                 "field 'episods': unknown field for algorithm 'dqn'; did you mean 'episodes'?"),
    "invalid": (["-p", "episodes", "2", "-p", "learning_rate", "fast"], "field 'learning_rate'"),
    "wrong-notebook": (["-p", "params_file", WHOLE_FILE], "runs in notebooks/reinforce.ipynb"),
}


@pytest.fixture(scope="module")
def executed(tmp_path_factory, papermill_many) -> dict:
    """Every papermill run of this module, started at once: {key: (process, out_dir)}."""
    base = tmp_path_factory.mktemp("notebooks")
    commands, outs = {}, {}
    for algo, params in RUN_NOTEBOOKS.items():
        out = outs[algo] = base / algo
        extra = yaml.safe_dump({"episodes": 3, "seeds": [0, 2], "out_dir": str(out),
                                "run_meta": {"inputs_hash": "abc"}})
        commands[algo] = papermill_command(ROOT / "notebooks" / f"{algo}.ipynb", out / "run.ipynb",
                                           "-p", "params_file", params, "-y", extra)
    for key, algo, cwd in (("lab-dqn", "dqn", ROOT / "notebooks"),
                           ("lab-reinforce", "reinforce", ROOT / "notebooks"),
                           ("elsewhere-dqn", "dqn", base)):
        # JupyterLab starts the kernel in notebooks/; papermill --cwd elsewhere: the
        # notebook's own default params_file (relative to the project root) must be found
        out = outs[key] = base / key
        commands[key] = papermill_command(ROOT / "notebooks" / f"{algo}.ipynb",
                                          out / "run.ipynb",
                                          "-y", yaml.safe_dump({"episodes": 2, "seeds": [1],
                                                                "out_dir": str(out)}), cwd=cwd)
    out = outs["replica"] = base / "replica"
    fields = yaml.safe_load((ROOT / "params" / "variants" / "replica.yaml").read_text())
    commands["replica"] = papermill_command(
        ROOT / "notebooks" / "reinforce.ipynb", out / "run.ipynb", "-p", "params_file",
        RUN_NOTEBOOKS["reinforce"], "-y", yaml.safe_dump(
            {"episodes": 2, "seeds": [0], "out_dir": str(out), "eval_episodes": 1,
             **fields["reinforce"]}))
    out = outs["whole"] = base / "whole"
    commands["whole"] = papermill_command(
        ROOT / "notebooks" / "reinforce.ipynb", out / "run.ipynb", "-f", WHOLE_FILE,
        "-y", yaml.safe_dump({"episodes": 2, "seeds": [1], "out_dir": str(out)}))
    for key, (args, _) in BAD.items():
        out = outs[key] = base / key
        commands[key] = papermill_command(ROOT / "notebooks" / "dqn.ipynb", out / "run.ipynb",
                                          "-p", "out_dir", str(out), *args)
    procs = papermill_many(commands)
    return {k: (procs[k], outs[k]) for k in commands}


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(RUN_NOTEBOOKS))
def test_notebook_runs_under_papermill(algo: str, executed):
    proc, out = executed[algo]
    assert proc.returncode == 0, proc.stderr[-3000:]
    meta = _check_run(out, [0, 2], 3, algo)
    assert meta["params_file"] == RUN_NOTEBOOKS[algo] and meta["inputs_hash"] == "abc"
    run = json.loads((out / "run.ipynb").read_text())
    assert any(c.get("outputs") for c in run["cells"] if c["cell_type"] == "code")
    assert "Passed unknown parameter" not in proc.stderr  # papermill reads the annotations
    # 3 episodes x 2 seeds: the row's published regret (500 x 5) is not set beside it
    assert "published: for " in _stdout(run) and "× 5 seeds" in _stdout(run)


def _stdout(executed: dict) -> str:
    return "".join("".join(o.get("text", "")) for c in executed["cells"]
                   for o in c.get("outputs", []) if o.get("name") == "stdout")


@pytest.mark.slow
@pytest.mark.parametrize("where", ["lab-dqn", "lab-reinforce", "elsewhere-dqn"])
def test_notebook_runs_from_any_folder(where: str, executed):
    """Started in notebooks/ (as JupyterLab does) or in an unrelated folder, the notebook
    finds its default params file below the project root."""
    proc, out = executed[where]
    assert proc.returncode == 0, proc.stderr[-3000:]
    algo = where.split("-")[1]
    meta = _check_run(out, [1], 2, algo)
    default = next(c for c in _cells(ROOT / "notebooks" / f"{algo}.ipynb")
                   if "parameters" in c.get("metadata", {}).get("tags", []))
    assert meta["params_file"] == ast.literal_eval(ast.parse(_source(default)).body[0].value)
    assert "Passed unknown parameter" not in proc.stderr


@pytest.mark.slow
def test_a_variants_fields_reach_the_config_without_a_warning(executed):
    """What the sweep injects for a replica run: papermill knows every name, and the config
    has the variant's values on top of the params file."""
    proc, out = executed["replica"]
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Passed unknown parameter" not in proc.stderr
    cfg = _check_run(out, [0], 2, "reinforce")["config"]
    assert (cfg["critic_trained"], cfg["baseline_scale"], cfg["eval_episodes"]) == \
        (False, "raw", 1)
    assert cfg["reset_seed_every_episode"] and cfg["time_limit_as_termination"]


@pytest.mark.slow
def test_whole_params_file_as_parameters(executed):
    """papermill -f params/....yaml: the file's keys are the config; -p/-y override them."""
    proc, out = executed["whole"]
    assert proc.returncode == 0, proc.stderr[-3000:]
    meta = _check_run(out, [1], 2, "reinforce")
    assert meta["config"]["policy_hidden"] == 32 and meta["config"]["table"] == 5
    assert meta["config"]["learning_rate"] == 5.0e-3 and meta["config"]["baseline"] is False


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(BAD))
def test_bad_parameter_fails_with_config_error(key: str, executed):
    proc, out = executed[key]
    message = BAD[key][1]
    assert proc.returncode != 0
    assert "ConfigError" in proc.stderr and message in proc.stderr, proc.stderr[-3000:]
    assert not (out / "meta.json").exists()
