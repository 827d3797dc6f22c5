"""Time the runs each wall-time claim compares, in isolation: reports/timings/isolated.csv.

The report's wall-time checks read that file (``rlstudy.timing``: the first episodes of
both runs, every seed, one torch thread, one run at a time, alternating, repeated). Run it
on a quiet machine, nothing else training; 12 repeats took about 26 minutes on one core
of this project's 2-core machine (December 2026). The 12 were sized from a 6-repeat pilot
(reports/timings/pilot.csv), which decides nothing:

    .venv/bin/python tools/time_isolated.py                 # study and replica, 12 repeats
    .venv/bin/python tools/time_isolated.py --repeats 3 --out /tmp/t.csv
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs-root", default=str(ROOT / "reports" / "runs"))
    ap.add_argument("--out", default=None,
                    help="where to write (default: timings/isolated.csv beside the runs root, "
                         "where the report reads it)")
    ap.add_argument("--repeats", type=int, default=12)
    args = ap.parse_args(argv)

    from rlstudy.report.checks import check_claims
    from rlstudy.report.store import load_runs, timings_path
    from rlstudy.results import provenance
    from rlstudy.timing import PREFIX_EPISODES, TimedPair, time_pairs, write_timings

    store = load_runs(args.runs_root)
    out = args.out or str(timings_path(args.runs_root))
    pairs = []
    for series in ("study", "replica"):
        claims = check_claims(store, None if series == "study" else series)
        for c in claims:
            if c.id.endswith("/wall-time") and len(c.runs) == 2:
                a, b = c.runs
                ma, mb = store.meta[a], store.meta[b]
                pairs.append(TimedPair(c.id, series, a, ma["config"], b, mb["config"],
                                       str(ma.get("inputs_hash") or ""),
                                       str(mb.get("inputs_hash") or "")))
    if not pairs:
        print(f"{args.runs_root}: no wall-time claim has both its runs", file=sys.stderr)
        return 2
    start = time.perf_counter()
    frame = time_pairs(pairs, args.repeats, log=lambda s: print(s, flush=True))
    info = {**provenance(), "cpu_model": _cpu_model(), "repeats": args.repeats,
            "prefix_episodes": {f"{a}/{e}": n for (a, e), n in PREFIX_EPISODES.items()},
            "elapsed_s": round(time.perf_counter() - start, 1),
            "how": "tools/time_isolated.py: one run at a time, sides alternating, repeated"}
    write_timings(frame, out, info)
    print(f"wrote {out} ({len(frame)} timings, {info['elapsed_s']} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
