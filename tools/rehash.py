"""Move committed runs to a new cache key without retraining — checked, never blind.

Use after a change that moves the inputs hash but not the numbers (a new way of computing
the key, code moved between modules). For every run of the profile it requires:

1. meta.json's ``inputs`` to give its ``inputs_hash`` (the record is whole);
2. the params file, profile, resolved config and variant digests to equal today's: the run
   is the same run;
3. its code and notebook digests to equal those the tree at ``--from REV`` computes (in a
   temporary git worktree, in a subprocess): it was made with REV's code;
4. its environment digest to be today's (the installed versions of the packages the run's
   code imports, and Python's major.minor), or an older key's record of it whose packages
   were those installed today: the digest of an environment.txt of this repository's
   history (or today's) whose pins of those packages equal today's, while every installed
   version equals its pin and the versions the run recorded are today's;
5. its device, resolved, to be the one the run recorded it trained on;
6. a derived run's source hash to be its source's, as stored or as REV computes it;
7. for one run per (algorithm, environment, variant) (every run with ``--every``), every
   seed's first ``--episodes`` episodes retrained (stacked, as the run trained) with today's
   code to equal the committed returns.csv bit for bit (``--verify``; on the CPU, where
   every committed run trained).
   Where they do not, and only with ``--accept-elsewhere``: if the run's record names
   another kind of CPU than this one's (its CPU facts; its platform where it has none), its
   package versions are today's, and REV's code retrains
   the same episodes to today's returns, the change moved no number here (the committed
   file is what the other machine computed; the key never held the machine): the run moves
   and its meta.json says so (``rehash``). Any other mismatch writes nothing;

and only then rewrites ``inputs_hash`` and ``inputs`` in meta.json (atomically). A run that
fails a check is listed and left alone (it stays stale and retrains), and so is a run
derived from it.

    .venv/bin/python tools/rehash.py --from 2c175e2 --profile full --verify --episodes 15
    .venv/bin/python tools/rehash.py --from 54a9018 --verify --every --accept-elsewhere
"""

from __future__ import annotations

import argparse
import contextlib
import json
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

_OLD_HASHES = """
import json, sys
from pathlib import Path
from rlstudy.sweep.plan import load_profile, plan
root = Path(sys.argv[1]); profile = sys.argv[2]
name, overrides = load_profile(profile, root / "params")
runs = plan(root / "params", root / "reports", root / "notebooks", name, overrides, root)
print(json.dumps({r.name: [r.inputs_hash, r.inputs] for r in runs}))
"""

_RETRAIN = """
import json, sys
import rlstudy
from rlstudy.config import make_config
r = rlstudy.train(make_config(json.loads(sys.argv[1]), "<rehash>")).returns
print(json.dumps(r[["seed", "episode", "return", "length"]].values.tolist()))
"""

#: inputs that must not move: the run is the same run
_SAME = ("params", "profile", "config", "variant")
#: inputs that must be REV's: the run was made with REV's code and notebook
_REVS = ("library", "notebook")


@contextlib.contextmanager
def rev_tree(rev: str) -> Iterator[Path]:
    """A temporary git worktree of ``rev``, removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="rehash-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), rev],
                       cwd=ROOT, check=True)
        try:
            yield tree
        finally:  # never hide the first error; prune what a failed remove leaves
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           check=False, capture_output=True)
            subprocess.run(["git", "worktree", "prune"], cwd=ROOT, check=False)


def _in_tree(tree: Path, code: str, *args: str) -> str:
    """The last line ``code`` prints, run with ``tree``'s library (on the CPU), in this
    process's environment: the kernel settings it holds (OPENBLAS_CORETYPE, MKL_CBWR, ...:
    :data:`rlstudy.results.KERNEL_ENV`) change the returns, so both codes run under the same."""
    import os

    out = subprocess.run([sys.executable, "-c", code, *args], cwd=tree,
                         env={**os.environ, "PYTHONPATH": str(tree / "lib"),
                              "CUDA_VISIBLE_DEVICES": ""},
                         check=True, capture_output=True, text=True).stdout
    return out.strip().splitlines()[-1]


def old_hashes(rev: str, profile: str) -> dict[str, Any]:
    """{run name: [inputs_hash, inputs]} as the tree at ``rev`` computes them."""
    with rev_tree(rev) as tree:
        return json.loads(_in_tree(tree, _OLD_HASHES, str(tree), profile))


def _first_episodes(run: Any, episodes: int) -> Any:
    """The config of every seed's first ``episodes`` episodes of ``run``, stacked as the run
    trained, no evaluation, on the CPU (a GPU would not run the CPU's acting path)."""
    from rlstudy.config import with_overrides

    return with_overrides(run.cfg, episodes=min(episodes, run.cfg.episodes), eval_episodes=0,
                          device="cpu")


#: every seed's first episodes as retrained: [seed, episode, return, length] rows
Episodes = list[list[Any]]


def retrain(run: Any, episodes: int) -> Episodes:
    """Every seed's first ``episodes`` episodes of ``run`` retrained with today's code."""
    import rlstudy

    new = rlstudy.train(_first_episodes(run, episodes)).returns
    return new[["seed", "episode", "return", "length"]].values.tolist()


def verify(run: Any, episodes: int, ours: Episodes) -> str | None:
    """None if ``ours`` (:func:`retrain`) equals the committed returns of every seed's first
    ``episodes`` episodes, else which seeds part from which episode."""
    import pandas as pd

    from rlstudy.verify import first_differences

    old = pd.read_csv(run.out_dir / "returns.csv")
    new = pd.DataFrame(ours, columns=["seed", "episode", "return", "length"])
    n = min(episodes, run.cfg.episodes)
    diff = first_differences(old[old["seed"].isin(run.cfg.seeds)], new, n)
    if not diff:
        return None
    return (f"{run.name}: " + ", ".join(f"seed {s} from episode {e}" for s, e in diff.items())
            + f" differ from returns.csv (of {len(run.cfg.seeds)} seeds, {n} episodes)")


def same_as_rev(run: Any, episodes: int, tree: Path, ours: Episodes) -> bool:
    """Whether the code at ``tree`` (REV's) retrains every seed's first ``episodes`` episodes
    of ``run`` to ``ours`` (today's, :func:`retrain`), return and length bit for bit."""
    from rlstudy.config import config_to_dict

    cfg = _first_episodes(run, episodes)
    return bool(json.loads(_in_tree(tree, _RETRAIN, json.dumps(config_to_dict(cfg)))) == ours)


def _environments(root: Path) -> dict[str, str]:
    """{old-style file digest: text} of every environment.txt in history and the tree."""
    from rlstudy.sweep.hashing import file_digest, sha

    revs = subprocess.run(["git", "log", "--format=%H", "--", "environment.txt"], cwd=root,
                          check=True, capture_output=True, text=True).stdout.split()
    texts = [subprocess.run(["git", "show", f"{r}:environment.txt"], cwd=root, check=True,
                            capture_output=True, text=True).stdout for r in revs]
    texts.append((root / "environment.txt").read_text())
    return {sha(t.replace("\r\n", "\n").encode()): t for t in texts} | {
        file_digest(root / "environment.txt"): texts[-1]}


def why_not(run: Any, meta: dict[str, Any], rev_inputs: dict[str, Any] | None,
            envs: dict[str, str], stored_hashes: dict[str, str], rev_hashes: dict[str, str],
            rev: str) -> str | None:
    """Why ``run`` may not move to the new key (None: it may)."""
    from rlstudy.sweep.hashing import canonical, sha

    stored = meta.get("inputs") or {}
    if sha(canonical(stored)) != meta.get("inputs_hash"):
        return "meta.json's inputs do not give its inputs_hash"
    if meta.get("device", "cpu") != "cpu":
        return f"trained on {meta['device']}; --verify retrains on the CPU"
    moved = [k for k in _SAME if stored.get(k) != run.inputs.get(k)]
    if moved:
        return f"its {', '.join(moved)} changed; it must retrain"
    device = run.inputs.get("device")
    if device is not None and device != meta.get("device", "cpu"):
        return f"its device resolves to {device} here, but it trained on {meta.get('device')}"
    if run.derived:
        source = run.source.name if run.source else None
        known = {stored_hashes.get(source), rev_hashes.get(source)} if source else set()
        ok = source is not None and stored.get("source") in known - {None}
        return None if ok else "its source run is not the one it was derived from"
    if rev_inputs is None:
        return f"not a run at {rev}"
    other = [k for k in _REVS if stored.get(k) != rev_inputs.get(k)]
    if other:
        return f"its {', '.join(other)} is not {rev}'s"
    if stored.get("environment") == run.inputs.get("environment"):
        return None  # today's installed versions of the packages its code imports
    return _environment_problem(run.cfg.algorithm, stored.get("environment", ""), meta, envs)


def _environment_problem(alg: str, stored: str, meta: dict[str, Any], envs: dict[str, str]
                         ) -> str | None:
    """Why a run whose environment digest is an older key's may not move (None: it may): its
    record must be the digest of pins equal to today's, today's installed versions must be
    those pins, and the versions the run recorded today's installed ones."""
    from rlstudy.sweep.hashing import installed_versions, pin_mismatch, training_pins

    text = envs.get(stored)
    if text is None:
        return "made with an environment this repository never had"
    today = (ROOT / "environment.txt").read_text()
    if training_pins(text, alg) != training_pins(today, alg):
        return "the pins of the packages its code imports changed since"
    mismatch = pin_mismatch(ROOT / "environment.txt")
    if mismatch:
        return f"today's installed versions are not the pins: {mismatch}"
    recorded = meta.get("versions") or {}
    for dist, version in installed_versions(alg):
        was = recorded.get(dist)
        if dist == "python" and was is not None:
            was = ".".join(str(was).split(".")[:2])
        if was is not None and was != version:
            return f"it recorded {dist} {was}, {version} is installed today"
    return None


def _verified(todo: list[tuple[Any, Any]], args: argparse.Namespace, problems: list[str],
              here: dict[str, Any]) -> list[str]:
    """Verify the runs of ``todo`` (one per kind, or every one with ``args.every``); append
    to ``problems`` every mismatch but those ``--accept-elsewhere`` explains: a run made on
    another machine (:func:`_made_elsewhere`) that REV's code and today's retrain alike
    here. Return those runs (they move)."""
    kinds: dict[Any, Any] = {}
    for run, _ in todo:
        if not run.derived:
            key = run.name if args.every else (run.cfg.algorithm, run.cfg.env, run.variant or "")
            kinds.setdefault(key, run)
    metas = {run.name: meta for run, meta in todo}
    failed, elsewhere = [], []
    for run in kinds.values():
        ours = retrain(run, args.episodes)
        problem = verify(run, args.episodes, ours)
        print(f"verify {run.name}: {problem or 'bit-identical'}", flush=True)
        if problem and args.accept_elsewhere and _made_elsewhere(metas[run.name], here):
            elsewhere.append((run, problem, ours))
        elif problem:
            failed.append(problem)
    problems += failed
    if failed or not elsewhere:
        return []
    with rev_tree(args.rev) as tree:
        moved = [r.name for r, _, ours in elsewhere if same_as_rev(r, args.episodes, tree, ours)]
    problems += [p for r, p, _ in elsewhere if r.name not in moved]
    return moved


def _made_elsewhere(meta: dict[str, Any], here: dict[str, Any]) -> bool:
    """Whether a run's ``meta`` names another kind of CPU than ``here`` (:func:`machine`):
    its recorded CPU facts (model, vector extensions, kernel settings) differ from this
    machine's, or, where
    the record has none, its platform does; and today's package versions (so that only the
    machine can explain its returns differing here)."""
    from rlstudy.results import package_versions

    made = meta.get("machine", {})
    if made.get("cpu") and here.get("cpu"):
        other = (made["cpu"], sorted(made.get("vector") or [])) != \
            (here["cpu"], sorted(here.get("vector") or []))
        if not other and "kernel_env" in made and "kernel_env" in here:
            other = made["kernel_env"] != here["kernel_env"]  # unknown settings: not elsewhere
    else:
        other = made.get("platform") != here["platform"]
    return other and meta.get("versions") == package_versions()


def move_timings(path: Path, moved: dict[str, str]) -> int:
    """Rewrite the isolated timings' ``inputs_hash`` of runs that moved to a new key without
    retraining (``moved``: old hash -> new), so that they still time those runs; the number
    of rows moved (the file is left alone when none does)."""
    import pandas as pd

    from rlstudy.results import atomic_write_text

    if not path.is_file() or not moved:
        return 0
    t = pd.read_csv(path, dtype={"inputs_hash": str})
    hit = t["inputs_hash"].isin(list(moved))
    if not hit.any():
        return 0
    t.loc[hit, "inputs_hash"] = t.loc[hit, "inputs_hash"].map(moved)
    atomic_write_text(path, t.to_csv(index=False))
    return int(hit.sum())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="rev", required=True, help="the revision of the old key")
    ap.add_argument("--profile", default="full")
    ap.add_argument("--verify", action="store_true",
                    help="retrain every seed's first --episodes episodes, one run per kind")
    ap.add_argument("--every", action="store_true",
                    help="with --verify: every trained run, not one per kind (a derived run "
                         "is its source's)")
    ap.add_argument("--accept-elsewhere", action="store_true",
                    help="with --verify: move a run made on another machine whose returns "
                         "this one retrains alike with REV's code and today's")
    ap.add_argument("--episodes", type=int, default=15,
                    help="with --verify: episodes of every seed retrained (default 15)")
    ap.add_argument("--dry-run", action="store_true", help="check, write nothing")
    args = ap.parse_args(argv)

    from rlstudy.results import atomic_write_text, machine
    from rlstudy.sweep.plan import load_profile, plan

    old = old_hashes(args.rev, args.profile)
    envs = _environments(ROOT)
    rev_env = subprocess.run(["git", "show", f"{args.rev}:environment.txt"], cwd=ROOT,
                             check=True, capture_output=True, text=True).stdout
    for _, inputs in old.values():  # REV's key of its environment: REV's environment.txt
        if inputs.get("environment"):
            envs.setdefault(inputs["environment"], rev_env)
    name, overrides = load_profile(args.profile, ROOT / "params")
    runs = plan(ROOT / "params", ROOT / "reports", ROOT / "notebooks", name, overrides, ROOT)
    metas = {r.name: json.loads((r.out_dir / "meta.json").read_text()) for r in runs
             if (r.out_dir / "meta.json").is_file()}
    stored_hashes = {n: m.get("inputs_hash") for n, m in metas.items()}
    todo: list[tuple[Any, Any]] = []
    refused: dict[str, str] = {}  # run name -> why it stays stale
    for run in runs:
        meta = metas.get(run.name)
        if meta is None or meta.get("inputs_hash") == run.inputs_hash:
            continue  # not trained, or already on the new key
        rev_inputs = old[run.name][1] if run.name in old else None
        problem = why_not(run, meta, rev_inputs, envs, stored_hashes,
                          {n: h for n, (h, _) in old.items()}, args.rev)
        if problem:
            refused[run.name] = problem
        else:
            todo.append((run, meta))
    for run, meta in list(todo):  # a run derived from one that stays stale stays stale
        if run.derived and run.source is not None and run.source.name in refused:
            todo.remove((run, meta))
            refused[run.name] = f"its source run {run.source.name} stays stale"
    problems: list[str] = []
    elsewhere: list[str] = []
    here = machine()
    if args.verify:
        elsewhere = _verified(todo, args, problems, here)
        for name in elsewhere:
            print(f"elsewhere {name}: made on another machine; this one retrains it alike with "
                  f"{args.rev}'s code and today's, both unlike its returns.csv; it moves")
    for name, why in refused.items():
        print(f"left stale: {name}: {why}")
    if problems:
        print(f"rehash: {len(problems)} runs retrain differently; nothing written")
        return 1
    if not args.dry_run:
        moved_hashes = {str(meta["inputs_hash"]): run.inputs_hash for run, meta in todo}
        for run, meta in todo:
            meta["inputs_hash"], meta["inputs"] = run.inputs_hash, run.inputs
            if run.name in elsewhere:
                meta["rehash"] = {"from": args.rev, "returns_made_elsewhere": True,
                                  "reproduced_with_both_codes_on": here}
            atomic_write_text(run.out_dir / "meta.json",
                              json.dumps(meta, indent=2, sort_keys=True) + "\n")
        from rlstudy.layout import runs_root
        from rlstudy.report.store import timings_path

        timed = move_timings(timings_path(ROOT / runs_root(name)), moved_hashes)
        if timed:
            print(f"rehash: {timed} isolated timings follow their runs to the new key")
    print(f"rehash: {len(todo)} runs {'would move' if args.dry_run else 'moved'} to the new key, "
          f"{len(refused)} left stale")
    return 0


if __name__ == "__main__":
    sys.exit(main())
