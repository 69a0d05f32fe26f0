"""The twelve metrics from given contacts on realistic BarrettHand grasps (target >= 1,000 grasps/s).

Contacts: per built-in object, ``--per-object`` grasps from grasplab's grasp sampler (the one
``grasplab reproduce goins`` uses, seed 0), closed by autograsp; every closed grasp that touches
the object is a contact set (with its contact-energy samples). Generating them is not timed;
they are written to a file of the run (or kept in ``--cache``) so that every timed run, the
baseline's included, uses the very same sets. Timed: ``compute_metrics_batch`` over the sets,
repeated ``--copies`` times in one call (a table of a few thousand grasps: a process pool's start
is paid once per call, as in real use), best of ``--repeats``, in three set-ups: 1 process;
1 process with 2 threads (``threads=2``: scipy's qhull releases the GIL); 2 processes
(``workers=2``). The 1-process run also splits the time between the wrench hulls
(``wrench_space_batch``) and the rest. Each timed run is a fresh subprocess; with
``--baseline-rev REV`` the same runs are made with revision REV's library (a temporary git
worktree), alternating with this checkout's, and the ratios are printed.

    .venv/bin/python benchmarks/bench_metrics_real.py --quick
    .venv/bin/python benchmarks/bench_metrics_real.py --per-object 60 --copies 4 --baseline-rev 09f0359

Prints one BENCHMARKS.md row per figure (figure | value | ratio | command | date | machine).
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import inspect
import json
import pickle
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import grasplab.metrics.compute as compute_module
from grasplab.metrics import EnergySamples, GraspContacts, ObjectGeometry, compute_metrics_batch

from _baseline import SRC, add_baseline_argument, alternate, baseline_checkout, grasplab_location, run_in, short
from _timing import clocked, load, row

QUICK = {"per_object": 8, "copies": 1, "repeats": 1, "rounds": 1}
NAMES = {"single": "1 process", "threads2": "1 process, 2 threads (threads=2)", "workers2": "2 processes"}


def contact_sets(per_object: int) -> dict:
    """{object: (ObjectGeometry, [GraspContacts], [EnergySamples | None])} of sampled, closed grasps.

    The grasp layer is imported here, not at the top: the timed child runs with a baseline
    revision's library, where these modules may live elsewhere; it needs only ``grasplab.metrics``.
    """
    from grasplab.geometry import BUILTIN_OBJECTS, builtin_object
    from grasplab.grasps import ObjectSurface, energy_samples, grasp_contacts, object_geometry, sample_grasps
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
    return data


def _fields(record) -> dict | None:
    """A metrics input record as a dict of its constructor's fields (arrays and numbers), or None."""
    if record is None:
        return None
    return {f.name: getattr(record, f.name) for f in dataclasses.fields(record) if f.init}


def save_sets(data: dict, path: Path) -> None:
    """Write contact sets as plain field dicts, so that a library of another revision (whose
    classes may live in other modules) rebuilds them with its own classes."""
    plain = {name: (_fields(geo), [_fields(c) for c in cs], [_fields(e) for e in es])
             for name, (geo, cs, es) in data.items()}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(pickle.dumps(plain))


def load_sets(path: Path) -> dict:
    """The contact sets of :func:`save_sets`, as this library's checked input records."""
    plain = pickle.loads(path.read_bytes())
    return {name: (ObjectGeometry(**geo), [GraspContacts(**c) for c in cs],
                   [None if e is None else EnergySamples(**e) for e in es])
            for name, (geo, cs, es) in plain.items()}


def time_setups(sets: Path, copies: int, repeats: int, setups: list[str]) -> dict:
    """Seconds (best of ``repeats``: total, of which wrench hulls) per set-up over all objects."""
    data = load_sets(sets)
    has_threads = "threads" in inspect.signature(compute_metrics_batch).parameters
    hull = [0.0]
    real_ws = getattr(compute_module, "wrench_space_batch", None)
    out = {"grasps": copies * sum(len(cs) for _, cs, _ in data.values()), "grasplab": grasplab_location()}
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
                    compute_module.wrench_space_batch = clocked(real_ws, hull)
                try:
                    t0 = time.perf_counter()
                    compute_metrics_batch(cs * copies, geo, es * copies, **kw)
                    total += time.perf_counter() - t0
                finally:
                    if real_ws is not None:
                        compute_module.wrench_space_batch = real_ws
                hull_total += hull[0]
            if total < best[0]:
                best = (total, hull_total)
        out[setup] = best
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-object", type=int, default=60, help="sampled grasps per built-in object")
    ap.add_argument("--copies", type=int, default=4, help="the contact sets repeated this many times per call")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cache", type=Path, default=None,
                    help="keep the contact sets in this file and reuse them in later runs (default: made per run)")
    add_baseline_argument(ap)
    ap.add_argument("--rounds", type=int, default=2, help="alternating rounds (with --baseline-rev)")
    ap.add_argument("--quick", action="store_true", help=f"small sizes to check the script runs: {QUICK}")
    ap.add_argument("--child", type=Path, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--setups", default="single,threads2,workers2", help=argparse.SUPPRESS)
    args = ap.parse_args()
    setups = args.setups.split(",")
    if args.child is not None:
        print(json.dumps(time_setups(args.child, args.copies, args.repeats, setups)))
        return
    if args.quick:
        args.per_object, args.copies, args.repeats, args.rounds = (QUICK[k] for k in ("per_object", "copies",
                                                                                     "repeats", "rounds"))
        cmd = ".venv/bin/python benchmarks/bench_metrics_real.py --quick"
    else:
        cmd = f".venv/bin/python benchmarks/bench_metrics_real.py --per-object {args.per_object} --copies {args.copies}"
    if args.baseline_rev:
        cmd += f" --baseline-rev {args.baseline_rev}"

    with tempfile.TemporaryDirectory(prefix="bench-metrics-real-") as tmp:
        sets = args.cache if args.cache is not None else Path(tmp) / "contacts.pkl"
        if not sets.exists():
            save_sets(contact_sets(args.per_object), sets)
        data = load_sets(sets)
        counts = collections.Counter(c.n_contacts for _, cs, _ in data.values() for c in cs)
        n_sets = sum(counts.values())
        print(f"# {n_sets} contact sets from {len(data) * args.per_object} sampled grasps; contacts per grasp "
              f"{dict(sorted(counts.items()))}; {load()}")
        child = ["--child", str(sets), "--copies", str(args.copies), "--repeats", str(args.repeats),
                 "--setups", ",".join(setups)]
        runs: dict[str, list[dict]] = {"now": [], "base": []}
        with baseline_checkout(args.baseline_rev) as base:
            sides = [("now", SRC)] + ([("base", base)] if base is not None else [])
            for r in range(args.rounds if base is not None else 1):
                for label, src in alternate(sides, r):
                    runs[label].append(run_in(src, __file__, child))
                    print(f"# round {r} {label}: {json.dumps(runs[label][-1])}; {load()}", flush=True)

    def best(label, setup):
        vals = [x[setup] for x in runs[label] if setup in x]
        return min(vals, key=lambda v: v[0]) if vals else None

    n = runs["now"][0]["grasps"]
    base_name = short(args.baseline_rev) if args.baseline_rev else None
    single = best("now", "single")
    for setup in setups:
        now = best("now", setup)
        if now is None:
            continue
        rate = n / now[0]
        value = f"**{rate:,.0f} grasps/s** ({'target 1,000 met' if rate >= 1000 else 'target 1,000 NOT met'})"
        if setup == "single":
            value += (f"; {now[0] / n * 1e3:.2f} ms/grasp = wrench hulls {now[1] / n * 1e3:.2f} ms "
                      f"({100 * now[1] / now[0]:.0f} %) + rest {(now[0] - now[1]) / n * 1e3:.2f} ms")
        ratios = []
        base = best("base", setup)
        if base is not None:
            ratios.append(f"x{base[0] / now[0]:.2f} vs {base_name} ({n / base[0]:,.0f} grasps/s)")
        if setup != "single" and single is not None:
            ratios.append(f"x{single[0] / now[0]:.2f} vs 1 process")
        figure = (f"12 metrics from given contacts, {n_sets} contact sets of sampled BarrettHand grasps on the "
                  f"{len(data)} built-ins x {args.copies} per call ({n} grasps), 8 cone edges, {NAMES[setup]}")
        print(row(figure, value, "; ".join(ratios), cmd))


if __name__ == "__main__":
    sys.exit(main())
