"""Wall time of `grasplab reproduce goins`, whole and per stage, with the machine's load.

    .venv/bin/python benchmarks/bench_reproduce.py                 # --quick (make demo's run; target <= 5 min)
    .venv/bin/python benchmarks/bench_reproduce.py --size full     # 522 grasps x 10 trials, 100 splits (<= 15 min)

Runs the reproduction into a fresh folder (a temporary one unless --out), so nothing is reused,
and prints the load averages before and after: on a shared machine a time means little without
the load it was taken under.
"""

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from grasplab.experiments.goins.study import reproduce_goins

TARGET_S = {"quick": 300, "full": 900}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", choices=sorted(TARGET_S), default="quick")
    ap.add_argument("--quick", action="store_const", dest="size", const="quick", help="the same as --size quick")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="run folder (must not hold a run); default a temporary one")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-reproduce-") as tmp:
        out = args.out if args.out is not None else Path(tmp) / "run"
        load0 = os.getloadavg()
        t0 = time.perf_counter()
        s = reproduce_goins(out, quick=args.size == "quick", seed=args.seed, workers=args.workers)
        wall = time.perf_counter() - t0
        load1 = os.getloadavg()
    target = TARGET_S[args.size]
    print(json.dumps({"size": args.size, "wall_s": round(wall, 1), "target_s": target, "met": wall <= target,
                      "stages_s": dict(s.timings), "cpus": os.cpu_count(),
                      "load_before": [round(x, 2) for x in load0], "load_after": [round(x, 2) for x in load1],
                      "grasps_in_table": s.sample.grasps_in_table,
                      "percent_good": round(s.sample.percent_good, 1),
                      "verdicts_hold": sum(v.holds is True for v in s.verdicts),
                      "verdicts_fail": sum(v.holds is False for v in s.verdicts),
                      "verdicts_undecided": sum(v.holds is None for v in s.verdicts)}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
