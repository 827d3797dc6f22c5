"""Command line of rlstudy: python -m rlstudy COMMAND (run, sweep, report, bench, verify).

Each command has its own --help; every error a user can cause prints one line and exits 2."""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import typing
from collections.abc import Sequence
from pathlib import Path

__all__ = ["main", "parse_seeds", "build_parser", "COMMANDS"]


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
    from rlstudy.config import ConfigError, load_config

    # the params file first: a mistake in it is one line before torch and matplotlib load
    cfg = load_config(args.params, episodes=args.episodes, seeds=args.seeds,
                      device=args.device)
    import matplotlib

    matplotlib.use("Agg")
    import rlstudy
    from rlstudy.runfiles import regret_line, write_run

    try:
        result = rlstudy.train(cfg, progress=not args.quiet, threads=args.threads)
    except ConfigError as err:  # e.g. device: cuda without a GPU: name the file
        raise ConfigError(f"{args.params}: {err}") from None
    write_run(result, cfg, Path(args.out).resolve(), str(args.params), {})  # shell paths: cwd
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
    """argparse with one-line errors: what is wrong and where the help is (exit 2). An
    ``epilog`` may be a function, called only when the help is shown (the params fields'
    help reads the config classes, which a one-line error does not need)."""

    def error(self, message: str) -> typing.NoReturn:
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")

    def format_help(self) -> str:
        if callable(self.epilog):
            self.epilog = self.epilog()
        return super().format_help()


#: The commands: (module whose add_parser(sub) defines it, None for run; its help line).
#: A command's module is imported only when that command is given, so ``--help`` and every
#: argument error come back in well under 2 s (no torch, no report); the help line is
#: repeated here for the list of commands (a test holds it equal to the module's).
COMMANDS: dict[str, tuple[str | None, str]] = {
    "run": (None, "train one params file (all its seeds at once) into --out"),
    "sweep": ("rlstudy.sweep.command",
              "run every params file through its notebook (cached, parallel)"),
    "report": ("rlstudy.report.build",
               "execute notebooks/report.ipynb on a profile's runs and write report.ipynb, "
               "report.html and report.pdf"),
    "bench": ("rlstudy.bench", "print seed-steps/s for stacked DQN and REINFORCE"),
    "verify": ("rlstudy.verify", "retrain every committed run's seeds and say which give its "
                                 "returns bit for bit here"),
}


def _add_run(sub: typing.Any) -> None:
    run = sub.add_parser("run", help=COMMANDS["run"][1],
                         description="Train one params file, all its seeds at once as one "
                                     "stack, and write its run folder (returns.csv, "
                                     "evaluation.csv, curve.png, meta.json) into --out.",
                         epilog=_fields_epilog,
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


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command line. ``command``: define only that command's arguments (the others are
    listed by name and help line, their modules not imported); None: every command's."""
    parser = _Parser(prog="python -m rlstudy", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=_Parser)
    for name, (module, help_line) in COMMANDS.items():
        if command is not None and name != command:
            sub.add_parser(name, help=help_line, add_help=False)
        elif module is None:
            _add_run(sub)
        else:
            importlib.import_module(module).add_parser(sub)
    return parser


def _rows_claimed_twice(args: argparse.Namespace) -> str | None:
    """Before a report: two params files claiming one table row (the sweep refuses them too)."""
    from rlstudy.layout import params_files
    from rlstudy.sweep.plan import duplicate_rows

    params = Path(args.params_dir or "params")
    return duplicate_rows(params_files(params), Path.cwd()) if params.is_dir() else None


def main(argv: Sequence[str] | None = None) -> int:
    """Run a command; its exit code (2: bad input, 130: Ctrl-C, 143: SIGTERM of a sweep,
    141: the reader of stdout went away, e.g. ``| head``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    command = argv[0] if argv and argv[0] in COMMANDS else ""
    args = build_parser(command).parse_args(argv)
    from rlstudy.config import ConfigError

    try:
        if args.command == "report" and (twice := _rows_claimed_twice(args)):
            raise ConfigError(twice)
        code = int(args.func(args))
        sys.stdout.flush()  # here, so that a closed pipe is caught below
        return code
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:  # the sweep raises Terminated for SIGTERM
        execute = sys.modules.get("rlstudy.sweep.execute")  # loaded if a sweep ran
        terminated = execute is not None and isinstance(err, execute.Terminated)
        print("terminated" if terminated else "interrupted", file=sys.stderr)
        return 143 if terminated else 130
    except BrokenPipeError:  # no traceback, and none at exit when Python flushes stdout
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
