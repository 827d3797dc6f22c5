"""Command line of rlstudy: python -m rlstudy COMMAND (run, sweep, report, bench).

Each command has its own --help; every error a user can cause prints one line and exits 2."""

from __future__ import annotations

import argparse
import os
import sys
import typing
from collections.abc import Sequence

__all__ = ["main", "parse_seeds"]


def parse_seeds(text: str) -> list[int]:
    """'0,1,2' or '0-4' -> [0, 1, 2] / [0, 1, 2, 3, 4]."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part[1:]:
            lo, hi = (int(x) for x in part.split("-", 1))
            if hi < lo:
                raise ValueError(f"the range {part} is reversed; write {hi}-{lo}")
            out.extend(range(lo, hi + 1))
        elif part:
            out.append(int(part))
    return out


SCRATCH = "reports/scratch/latest"


def _threads_arg(text: str) -> int | None:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: give a number of threads >= 1, or 0")
    return n or None


def _seeds_arg(text: str) -> list[int]:
    try:
        return parse_seeds(text)
    except ValueError as err:
        why = str(err) if "reversed" in str(err) else "give seeds like 0,1,2 or 0-4"
        raise argparse.ArgumentTypeError(f"{text!r}: {why}") from None


def _cmd_run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import rlstudy
    from rlstudy.config import ConfigError
    from rlstudy.runfiles import regret_line, write_run

    cfg = rlstudy.load_config(args.params, episodes=args.episodes, seeds=args.seeds,
                              device=args.device)
    try:
        result = rlstudy.train(cfg, progress=not args.quiet, threads=args.threads)
    except ConfigError as err:  # e.g. device: cuda without a GPU: name the file
        raise ConfigError(f"{args.params}: {err}") from None
    write_run(result, cfg, args.out, str(args.params), {})
    speed = result.seed_steps / max(result.wall_time_s, 1e-9)
    print(f"{args.out}: {regret_line(result.returns, float(cfg.optimal_return))} "  # type: ignore[arg-type]
          f"{list(cfg.seeds)}, {result.wall_time_s:.1f} s, {speed:,.0f} seed-steps/s")
    return 0


def _fields_epilog() -> str:
    """The params file's fields and what each means, grouped: every run, dqn, reinforce."""
    import textwrap

    from rlstudy.config import DQNConfig, ReinforceConfig, field_help

    dqn, reinforce = field_help(DQNConfig), field_help(ReinforceConfig)
    common = [n for n in dqn if n in reinforce]
    lines = ["params file fields (flat YAML; write floats as 1.0e-4):"]
    for title, helps, names in (("every run", dqn, common),
                                ("dqn", dqn, [n for n in dqn if n not in reinforce]),
                                ("reinforce", reinforce, [n for n in reinforce if n not in dqn])):
        lines.append(f"  {title}:")
        for n in names:
            lines += textwrap.wrap(helps[n], 96, initial_indent=f"    {n:<26} ",
                                   subsequent_indent=" " * 31)
    return "\n".join(lines)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: what is wrong and where the help is (exit 2)."""

    def error(self, message: str) -> typing.NoReturn:
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m rlstudy", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="train one params file (all its seeds at once) into --out",
                         description="Train one params file, all its seeds at once as one "
                                     "stack, and write its run folder (returns.csv, "
                                     "evaluation.csv, curve.png, meta.json) into --out.",
                         epilog=_fields_epilog(),
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    run.add_argument("params", help="a params YAML file, e.g. params/dqn/cartpole/....yaml")
    run.add_argument("--episodes", type=int, help="override episodes per seed")
    run.add_argument("--seeds", type=_seeds_arg, help="override seeds, e.g. 0,1,2 or 0-4")
    run.add_argument("--device", choices=["auto", "cpu", "cuda"], help="override the device")
    run.add_argument("--out", default=SCRATCH, help=f"output directory (default {SCRATCH}, "
                                                     "which git ignores)")
    run.add_argument("--threads", type=_threads_arg, default=1,
                     help="torch threads while training (default 1: the networks are tiny and "
                          "one thread is never much slower, while more threads than free cores "
                          "made a run 20x slower; 0: torch's own setting)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=_cmd_run)

    from rlstudy import bench, report, sweep

    sweep.add_parser(sub)
    report.add_parser(sub)
    bench.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run a command; its exit code (2: bad input, 130: Ctrl-C, 143: SIGTERM of a sweep,
    141: the reader of stdout went away, e.g. ``| head``)."""
    from rlstudy.config import ConfigError
    from rlstudy.sweep import Terminated

    args = build_parser().parse_args(argv)
    try:
        code = int(args.func(args))
        sys.stdout.flush()  # here, so that a closed pipe is caught below
        return code
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:  # the sweep raises Terminated for SIGTERM
        print("terminated" if isinstance(err, Terminated) else "interrupted", file=sys.stderr)
        return 143 if isinstance(err, Terminated) else 130
    except BrokenPipeError:  # no traceback, and none at exit when Python flushes stdout
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
