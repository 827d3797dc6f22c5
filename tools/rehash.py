"""Move committed runs to a new cache key without retraining — checked, never blind.

Use after a change that moves the inputs hash but not the numbers (a new way of computing
the key, code moved between modules). For every run of the profile it:

1. computes the run's inputs hash as the tree at ``--from REV`` computed it (in a temporary
   git worktree, in a subprocess) and requires it to equal the hash in the run's meta.json:
   the run was up to date under the old key;
2. requires the params file, profile, resolved config, variant and environment.txt digests
   to be the same under both keys: only code or notebook digests may move;
3. retrains, for one run per (algorithm, environment, variant), seed 0's first
   ``--episodes`` episodes with today's code and requires its returns to equal the
   committed returns.csv bit for bit (``--verify``);
4. only then rewrites ``inputs_hash`` and ``inputs`` in meta.json (atomically).

A run that fails 1 or 2 is listed and left alone (it stays stale and retrains).

    .venv/bin/python tools/rehash.py --from b74f151 --profile full --verify --episodes 15
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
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

#: inputs that must not move: the run is the same run
_SAME = ("params", "profile", "config", "variant", "environment")


def old_hashes(rev: str, profile: str) -> dict[str, Any]:
    """{run name: [inputs_hash, inputs]} as the tree at ``rev`` computes them."""
    with tempfile.TemporaryDirectory(prefix="rehash-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), rev],
                       cwd=ROOT, check=True)
        try:
            out = subprocess.run([sys.executable, "-c", _OLD_HASHES, str(tree), profile],
                                 cwd=tree, env={"PYTHONPATH": str(tree / "lib"),
                                                "PATH": "/usr/bin:/bin"},
                                 check=True, capture_output=True, text=True).stdout
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           check=True)
    return json.loads(out.strip().splitlines()[-1])


def verify(run: Any, episodes: int) -> str | None:
    """None if seed 0's first ``episodes`` episodes retrain to the committed returns."""
    import pandas as pd

    import rlstudy
    from rlstudy.config import with_overrides

    seed = run.cfg.seeds[0]
    cfg = with_overrides(run.cfg, episodes=episodes, seeds=[seed], eval_episodes=0)
    new = rlstudy.train(cfg).returns
    old = pd.read_csv(run.out_dir / "returns.csv")
    old = old[(old["seed"] == seed) & (old["episode"] < episodes)].reset_index(drop=True)
    for col in ("return", "length"):
        if not (new[col].to_numpy() == old[col].to_numpy()).all():
            return f"{run.name}: seed {seed}'s {col} differ from returns.csv"
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="rev", required=True, help="the revision of the old key")
    ap.add_argument("--profile", default="full")
    ap.add_argument("--verify", action="store_true", help="retrain a few episodes per kind")
    ap.add_argument("--episodes", type=int, default=15)
    ap.add_argument("--dry-run", action="store_true", help="check, write nothing")
    args = ap.parse_args(argv)

    from rlstudy.results import atomic_write_text
    from rlstudy.sweep.plan import load_profile, plan

    old = old_hashes(args.rev, args.profile)
    name, overrides = load_profile(args.profile, ROOT / "params")
    runs = plan(ROOT / "params", ROOT / "reports", ROOT / "notebooks", name, overrides, ROOT)
    todo, refused = [], []
    for run in runs:
        meta_path = run.out_dir / "meta.json"
        if not meta_path.is_file() or run.name not in old:
            continue
        meta = json.loads(meta_path.read_text())
        old_hash, old_inputs = old[run.name]
        if meta.get("inputs_hash") == run.inputs_hash:
            continue  # already on the new key
        if meta.get("inputs_hash") != old_hash:
            refused.append(f"{run.name}: was not up to date at {args.rev}")
            continue
        moved = [k for k in _SAME if old_inputs.get(k) != run.inputs.get(k)]
        if moved:
            refused.append(f"{run.name}: its {', '.join(moved)} changed; it must retrain")
            continue
        todo.append((run, meta))
    problems = []
    if args.verify:
        kinds: dict[tuple[str, str, str], Any] = {}
        for run, _ in todo:
            if not run.derived:
                kinds.setdefault((run.cfg.algorithm, run.cfg.env, run.variant or ""), run)
        for run in kinds.values():
            problem = verify(run, args.episodes)
            print(f"verify {run.name}: {problem or 'bit-identical'}", flush=True)
            if problem:
                problems.append(problem)
    for line in refused:
        print("left stale:", line)
    if problems:
        print(f"rehash: {len(problems)} runs retrain differently; nothing written")
        return 1
    if not args.dry_run:
        for run, meta in todo:
            meta["inputs_hash"], meta["inputs"] = run.inputs_hash, run.inputs
            atomic_write_text(run.out_dir / "meta.json", json.dumps(meta, indent=2, sort_keys=True) + "\n")
    print(f"rehash: {len(todo)} runs {'would move' if args.dry_run else 'moved'} to the new key, "
          f"{len(refused)} left stale")
    return 0


if __name__ == "__main__":
    sys.exit(main())
