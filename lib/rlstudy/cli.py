"""Command line: ``python -m rlstudy {run,sweep,report,bench} ...``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

__all__ = ["main", "parse_seeds"]


def parse_seeds(text: str) -> list[int]:
    """'0,1,2' or '0-4' -> [0, 1, 2] / [0, 1, 2, 3, 4]."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part[1:]:
            lo, hi = part.split("-", 1)
            out.extend(range(int(lo), int(hi) + 1))
        elif part:
            out.append(int(part))
    return out


def _seeds_arg(text: str) -> list[int]:
    try:
        return parse_seeds(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give seeds like 0,1,2 or 0-4") from None


def _cmd_run(args: argparse.Namespace) -> int:
    import rlstudy
    from rlstudy.config import config_hash, config_to_dict
    from rlstudy.metrics import mean_std
    from rlstudy.results import save_run

    cfg = rlstudy.load_config(args.params, episodes=args.episodes, seeds=args.seeds,
                              device=args.device)
    result = rlstudy.train(cfg, progress=not args.quiet)
    out = save_run(result, args.out, config_to_dict(cfg), config_hash(cfg),
                   {"params_file": str(args.params)})
    m, s = mean_std(rlstudy.regret(result.returns, cfg.optimal_return))
    print(f"{out}: regret {m:,.1f} ± {s:,.1f} over seeds {list(cfg.seeds)}, "
          f"{result.wall_time_s:.1f} s, {result.seed_steps / result.wall_time_s:,.0f} seed-steps/s")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rlstudy", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="train one params file (all its seeds at once) into --out")
    run.add_argument("params", help="a params YAML file, e.g. params/dqn/cartpole/....yaml")
    run.add_argument("--episodes", type=int, help="override episodes per seed")
    run.add_argument("--seeds", type=_seeds_arg, help="override seeds, e.g. 0,1,2 or 0-4")
    run.add_argument("--device", choices=["auto", "cpu", "cuda"], help="override the device")
    run.add_argument("--out", default="runs/latest", help="output directory (default runs/latest)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=_cmd_run)

    from rlstudy import bench, report, sweep

    sweep.add_parser(sub)
    report.add_parser(sub)
    bench.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from rlstudy.config import ConfigError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
