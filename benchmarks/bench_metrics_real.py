"""The twelve metrics from given contacts on realistic BarrettHand grasps (issue 4 §5: >= 1,000 grasps/s).

Contacts: per built-in object, ``--per-object`` grasps from grasplab's grasp sampler (the one
``grasplab reproduce goins`` uses, seed 0), closed by autograsp; every closed grasp that touches
the object is a contact set (with its contact-energy samples). Generating them is not timed;
they are cached in ``--cache`` so that later runs and the baseline use the very same sets.
Timed: ``compute_metrics_batch`` over the sets, repeated ``--copies`` times in one call (a table
of a few thousand grasps: a process pool's start is paid once per call, as in real use), best of
``--repeats``, in three set-ups: 1 process; 1 process with 2 threads (``threads=2``: scipy's
qhull releases the GIL); 2 processes (``workers=2``). The 1-process run also splits the time
between the wrench hulls (``wrench_space_batch``) and the rest. With ``--baseline-src DIR`` (the
``src`` of another checkout) the 1-process and 2-process runs are repeated in subprocesses with
DIR first on ``PYTHONPATH``, alternating with this checkout's, and the ratios are printed.

    .venv/bin/python benchmarks/bench_metrics_real.py [--baseline-src /tmp/base/src]

Prints one BENCHMARKS.md row per figure (figure | value | command | machine | date).
"""

from __future__ import annotations

import argparse
import collections
import datetime as dt
import inspect
import json
import os
import pickle
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_metrics import _load, _machine, clocked  # noqa: E402


def contact_sets(per_object: int, cache: Path) -> dict:
    """{object: (ObjectGeometry, [GraspContacts], [EnergySamples | None])}, built once and cached."""
    if cache.exists():
        return pickle.loads(cache.read_bytes())
    from grasplab.experiments.grasp_metrics import ObjectSurface, energy_samples, grasp_contacts, object_geometry
    from grasplab.experiments.sampling import sample_grasps
    from grasplab.geometry import BUILTIN_OBJECTS, builtin_object
    from grasplab.hands import barrett_hand
    from grasplab.sim.autograsp import AutoGrasper

    hand = barrett_hand()
    data = {}
    for name in BUILTIN_OBJECTS:
        obj = builtin_object(name)
        ag = AutoGrasper(hand, obj)
        grasps = sample_grasps(obj, hand, per_object, seed=0, grasper=ag)
        geo, _ = object_geometry(obj)
        surface = ObjectSurface(obj)
        cs, es = [], []
        for r in ag.close_many(grasps, samples=True):
            if not r.feasible:
                continue
            r = r.merged(0.002)
            if r.n_contacts:
                cs.append(grasp_contacts(r, hand))
                es.append(energy_samples(r, surface))
        data[name] = (geo, cs, es)
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_bytes(pickle.dumps(data))
    return data


def time_setups(cache: Path, copies: int, repeats: int, setups: list[str]) -> dict:
    """Seconds (best of ``repeats``) per set-up over all objects, with the code on sys.path."""
    import grasplab.metrics.compute as C
    from grasplab.metrics import compute_metrics_batch

    data = pickle.loads(cache.read_bytes())
    has_threads = "threads" in inspect.signature(compute_metrics_batch).parameters
    hull = [0.0]
    real_ws = getattr(C, "wrench_space_batch", None)
    out = {"grasps": copies * sum(len(cs) for _, cs, _ in data.values())}
    for setup in setups:
        if setup == "threads2" and not has_threads:
            continue
        kw = {"workers": 2} if setup == "workers2" else ({"threads": 2} if setup == "threads2" else {})
        best = (np.inf, 0.0)
        for _ in range(repeats):
            total = hull_total = 0.0
            for geo, cs, es in data.values():
                if not cs:
                    continue
                hull[0] = 0.0
                if setup == "single" and real_ws is not None:
                    C.wrench_space_batch = clocked(real_ws, hull)
                try:
                    t0 = time.perf_counter()
                    compute_metrics_batch(cs * copies, geo, es * copies, **kw)
                    total += time.perf_counter() - t0
                finally:
                    if real_ws is not None:
                        C.wrench_space_batch = real_ws
                hull_total += hull[0]
            if total < best[0]:
                best = (total, hull_total)
        out[setup] = best
    return out


def _child(src: Path, cache: Path, copies: int, repeats: int, setups: list[str]) -> dict:
    env = dict(os.environ, PYTHONPATH=f"{src}{os.pathsep}{HERE}")
    cmd = [sys.executable, __file__, "--child", str(cache), "--copies", str(copies), "--repeats", str(repeats),
           "--setups", ",".join(setups)]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-object", type=int, default=60, help="sampled grasps per built-in object")
    ap.add_argument("--copies", type=int, default=4, help="the contact sets repeated this many times per call")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cache", type=Path, default=Path("/tmp/grasplab-bench/real_contacts.pkl"))
    ap.add_argument("--baseline-src", type=Path, default=None)
    ap.add_argument("--rounds", type=int, default=2, help="alternating rounds with --baseline-src")
    ap.add_argument("--child", type=Path, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--setups", default="single,threads2,workers2", help=argparse.SUPPRESS)
    args = ap.parse_args()
    setups = args.setups.split(",")
    if args.child is not None:
        print(json.dumps(time_setups(args.child, args.copies, args.repeats, setups)))
        return

    data = contact_sets(args.per_object, args.cache)
    counts = collections.Counter(c.n_contacts for _, cs, _ in data.values() for c in cs)
    n_sets = sum(counts.values())
    print(f"# {n_sets} contact sets from {9 * args.per_object} sampled grasps; contacts per grasp "
          f"{dict(sorted(counts.items()))}; {_load()}")
    src = HERE.parent / "src"
    runs: dict[str, list[dict]] = {"now": [], "base": []}
    for r in range(args.rounds if args.baseline_src else 1):
        order = [("now", src), ("base", args.baseline_src)] if args.baseline_src else [("now", src)]
        for label, path in (order if r % 2 == 0 else order[::-1]):
            runs[label].append(_child(path, args.cache, args.copies, args.repeats, setups))
            print(f"# round {r} {label}: {json.dumps(runs[label][-1])}; {_load()}", flush=True)

    def best(label, setup):
        vals = [x[setup] for x in runs[label] if setup in x]
        return min(vals, key=lambda v: v[0]) if vals else None

    n = runs["now"][0]["grasps"]
    cmd = f"`.venv/bin/python benchmarks/bench_metrics_real.py --per-object {args.per_object} --copies {args.copies}"
    cmd += f" --baseline-src {args.baseline_src}`" if args.baseline_src else "`"
    names = {"single": "1 process", "threads2": "1 process, 2 threads (threads=2)", "workers2": "2 processes"}
    date, machine = dt.date.today().isoformat(), _machine()
    for setup in setups:
        now = best("now", setup)
        if now is None:
            continue
        rate = n / now[0]
        value = f"**{rate:,.0f} grasps/s** ({'target 1,000 met' if rate >= 1000 else 'target 1,000 NOT met'})"
        if setup == "single":
            value += (f"; {now[0] / n * 1e3:.2f} ms/grasp = wrench hulls {now[1] / n * 1e3:.2f} ms "
                      f"({100 * now[1] / now[0]:.0f} %) + rest {(now[0] - now[1]) / n * 1e3:.2f} ms")
        base = best("base", setup) if args.baseline_src else None
        if base is not None:
            value += f"; baseline {n / base[0]:,.0f} grasps/s: x{base[0] / now[0]:.2f}"
        figure = (f"12 metrics from given contacts, {n_sets} contact sets of sampled BarrettHand grasps on the 9 "
                  f"built-ins x {args.copies} per call ({n} grasps), 8 cone edges, {names[setup]}")
        print(f"| {figure} | {value}; {_load()} | {cmd} | {machine} | {date} |")


if __name__ == "__main__":
    main()
