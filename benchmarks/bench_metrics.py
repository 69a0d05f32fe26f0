"""Throughput of the twelve metrics from given contacts (target >= 1,000 grasps/s).

Synthetic BarrettHand-like grasps (grasplab.metrics.examples) in four contact patterns: on a box,
3 fingertip contacts (precision), + palm (4), 2 links per finger + palm (7); and 3 fingertip
contacts on the side of a soda-can-sized cylinder (normals not parallel, the closed-form
three-contact hull applies; on the box the thumb and fingers have parallel normals and qhull is
used). For each pattern, in one process and alternating run by run (the machine is shared):

* all twelve metrics via compute_metrics_batch, as shipped and with the closed-form
  three-contact hull switched off in this process ("qhull only": every hull through qhull),
  with the time split between the wrench hull and the rest;
* the wrench hull alone on the same wrench sets: grasplab's dispatcher one grasp at a time and
  ``wrench_space_batch`` on chunks of 64 (what compute_metrics_batch does); qhull with a tiny
  fixed joggle and ``Qt`` (``wrench._hull_quality``, the path of four or more contacts); qhull
  with scipy's default options for 6-D (``Qx``, exact pre-merges, no joggle; epsilon from the
  facet offsets: GraspIt!'s computation); and a Dex-Net-style epsilon (the same hull, then the
  minimum-norm point of every facet by a non-negative least-squares QP, as Dex-Net's
  ``ferrari_canny_L1`` does with cvxopt), on a few grasps only because it is slow;
* agreement of epsilon and volume with the unjoggled ``Qx`` hull (the exact reference).

    .venv/bin/python benchmarks/bench_metrics.py --quick     # 40 grasps per pattern, one repeat
    .venv/bin/python benchmarks/bench_metrics.py --grasps 300 --edges 8

Prints one BENCHMARKS.md row per figure (figure | value | ratio | command | date | machine).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.optimize import nnls
from scipy.spatial import ConvexHull

import grasplab.metrics.compute as compute_module
import grasplab.metrics.wrench as wrench_module
from grasplab.metrics import GraspContacts, MetricsConfig, compute_metrics_batch
from grasplab.metrics.cones import primitive_wrenches
from grasplab.metrics.examples import box_grasp, box_object, cylinder_object
from grasplab.metrics.hull3 import three_cone_quality

from _timing import best_of, clocked, load, row  # benchmarks/ (the script's folder) is on sys.path

PATTERNS = {
    "3 contacts (box)": ("box", 1, False),
    "4 contacts (box)": ("box", 1, True),
    "7 contacts (box)": ("box", 2, True),
    "3 contacts (cylinder)": ("cylinder", 1, False),
}
CYL_RADIUS, CYL_HALF_HEIGHT = 0.033, 0.061
QUICK = {"grasps": 40, "repeats": 1, "dexnet": 2}


def _cylinder_grasp(template: GraspContacts, rng: np.random.Generator) -> GraspContacts:
    """A box example grasp with its three fingertip contacts moved onto a cylinder's side."""
    ang = rng.uniform(0, 2 * np.pi) + np.array([0.0, 2.3, 4.1]) + rng.normal(0, 0.3, 3)
    z = rng.uniform(-0.8, 0.8, 3) * CYL_HALF_HEIGHT
    pts = np.stack([CYL_RADIUS * np.cos(ang), CYL_RADIUS * np.sin(ang), z], axis=1)
    nrm = -np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    return GraspContacts(pts, nrm, np.arange(3), template.fingertips, template.palm_position, template.palm_frame,
                         template.joint_values, template.joint_limits, template.joint_finger, template.spread,
                         template.spread_limits)


def _grasps(kind: str, links: int, palm: bool, n: int):
    rng = np.random.default_rng(0)
    out = []
    for _ in range(n):
        g, e = box_grasp(links_per_finger=links, palm_contact=palm, jitter=0.004, rng=rng, height=rng.uniform(-0.04, 0.04))
        out.append((_cylinder_grasp(g, rng) if kind == "cylinder" else g, e))
    return [g for g, _ in out], [e for _, e in out]


def _qhull_default(w: np.ndarray, tol: float) -> tuple[float, float, ConvexHull]:
    """GraspIt!-style: scipy's default qhull options for 6-D (Qx), no joggle, min facet offset."""
    hull = ConvexHull(w)
    eps = -float(np.max(hull.equations[:, -1]))
    return (eps if eps > tol else 0.0), float(hull.volume), hull


def _dexnet_epsilon(w: np.ndarray, hull: ConvexHull) -> float:
    """Dex-Net style: the smallest distance from the origin to any facet simplex, each a QP
    min ||F^T l|| over l >= 0, sum l = 1 (here by NNLS with the sum as a heavy extra row)."""
    best = np.inf
    for simplex in hull.simplices:
        f = w[simplex]
        a = np.vstack([f.T, 1e3 * np.ones((1, f.shape[0]))])
        lam, _ = nnls(a, np.r_[np.zeros(w.shape[1]), 1e3])
        best = min(best, float(np.linalg.norm(f.T @ lam)))
    inside = bool(np.all(hull.equations[:, -1] < 0))
    return best if inside else 0.0


def _wrench_sets(contacts, obj, cfg):
    """Per grasp: (primitive wrenches, kept mask, kept wrenches, qhull tolerance)."""
    sets = []
    for g in contacts:
        w, keep = primitive_wrenches(
            g.points, g.normals, np.full(g.n_contacts, cfg.friction), np.broadcast_to(obj.center_of_mass, (g.n_contacts, 3)),
            np.full(g.n_contacts, obj.max_radius), np.broadcast_to(g.points.mean(axis=0), (g.n_contacts, 3)), cfg.edges, False)
        flat = w[keep]
        sets.append((w, keep, flat, wrench_module.RELATIVE_TOLERANCE * float(np.max(np.linalg.norm(flat, axis=1)))))
    return sets


def _one_hull(w, keep):
    """Epsilon and volume of one grasp's wrenches through the hull core, as wrench_space computes them."""
    eps, vol, _ = wrench_module._qualities(w, keep, np.array([w.shape[0]]), 1)
    return eps[0], vol[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=400, help="grasps per contact pattern")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3,
                    help="best of this many timed runs (alternating as shipped / qhull only)")
    ap.add_argument("--edges", type=int, default=8, help="friction-cone edges (default 8, as GraspIt!/Dex-Net)")
    ap.add_argument("--dexnet", type=int, default=5, help="grasps per pattern for the slow Dex-Net-style epsilon")
    ap.add_argument("--quick", action="store_true", help=f"small sizes to check the script runs: {QUICK}")
    args = ap.parse_args()
    if args.quick:
        args.grasps, args.repeats, args.dexnet = QUICK["grasps"], QUICK["repeats"], QUICK["dexnet"]
        cmd = f".venv/bin/python benchmarks/bench_metrics.py --quick --workers {args.workers} --edges {args.edges}"
    else:
        cmd = (f".venv/bin/python benchmarks/bench_metrics.py --grasps {args.grasps} --workers {args.workers} "
               f"--edges {args.edges}")

    cfg = MetricsConfig(friction=0.5, edges=args.edges)
    objects = {"box": box_object((0.03, 0.04, 0.08)), "cylinder": cylinder_object(CYL_RADIUS, CYL_HALF_HEIGHT)}
    real_quality, real_closed = _one_hull, three_cone_quality
    real_batch, real_closed_batch = compute_module.wrench_space_batch, wrench_module.three_cone_quality_batch
    clock = [0.0]
    timed_batch = clocked(real_batch, clock)

    def no_closed_form(cones, tolerance):
        nan = np.full(cones.shape[0], np.nan)
        return nan, nan, np.zeros(cones.shape[0], dtype=bool)

    rows = []
    print(f"# start: {load()}")
    for label, (kind, links, palm) in PATTERNS.items():
        obj = objects[kind]
        contacts, energy = _grasps(kind, links, palm, args.grasps)
        n = len(contacts)
        compute_metrics_batch(contacts[:20], obj, energy[:20], cfg)  # warm caches

        # ---- all twelve metrics, as shipped / qhull only, alternating
        best = {"shipped": (np.inf, 0.0), "qhull": (np.inf, 0.0)}
        tables = {}
        # the closed form is switched off in this process only: with workers the "qhull only"
        # run would use the closed form again, so it is measured with one process only
        modes = ("shipped", "qhull") if args.workers == 1 else ("shipped",)
        for _ in range(args.repeats):
            for mode in modes:
                if mode == "qhull":
                    wrench_module.three_cone_quality_batch = no_closed_form
                compute_module.wrench_space_batch = timed_batch
                clock[0] = 0.0
                try:
                    t0 = time.perf_counter()
                    tables[mode] = compute_metrics_batch(contacts, obj, energy, cfg, workers=args.workers, chunk_size=100)
                    elapsed = time.perf_counter() - t0
                finally:
                    compute_module.wrench_space_batch = real_batch
                    wrench_module.three_cone_quality_batch = real_closed_batch
                if elapsed < best[mode][0]:
                    best[mode] = (elapsed, clock[0])
        for t in tables.values():
            assert t.n_failed == 0 and np.isfinite(t.values).all()
        procs = f"{args.workers} process{'es' if args.workers > 1 else ''}"
        figure = f"12 metrics from given contacts, {label} x {args.edges} cone edges, {procs}"
        ta, ha = best["shipped"]
        value = f"{n / ta:,.0f} grasps/s ({'target 1,000 met' if n / ta >= 1000 else 'target 1,000 NOT met'})"
        if args.workers != 1:
            rows.append(row(figure, value + ", pool start included", "", cmd))
            print(f"# {label}: {n} grasps, {ta / n * 1e3:.3f} ms/grasp, {load()}")
            continue
        tb, hb = best["qhull"]
        drift = np.nanmax(np.abs(tables["shipped"].values - tables["qhull"].values)
                          / np.maximum(np.abs(tables["qhull"].values), 1e-300), axis=0)
        value += (f"; {ta / n * 1e3:.2f} ms/grasp = wrench hull {ha / n * 1e3:.2f} ms ({100 * ha / ta:.0f} %) + rest "
                  f"{(ta - ha) / n * 1e3:.2f} ms; epsilon within {drift[9]:.1e}, wrench volume within {drift[10]:.1e} "
                  f"of qhull only")
        ratio = f"x{tb / ta:.2f} vs qhull only ({n / tb:,.0f} grasps/s, hull {hb / n * 1e3:.2f} ms)"
        rows.append(row(figure, value, ratio, cmd))
        print(f"# {label}: {n} grasps, as shipped {ta / n * 1e3:.3f} ms/grasp, qhull only {tb / n * 1e3:.3f} ms/grasp, "
              f"force closure {np.mean(tables['shipped'].force_closure):.0%}, {load()}")

        # ---- the wrench hull alone, same wrench sets, four computations
        sets = _wrench_sets(contacts, obj, cfg)
        res = {}

        def run_one():
            res["one"] = [real_quality(w, k)[:2] for w, k, _, _ in sets]

        counts = np.array([g.n_contacts for g in contacts])
        padded = np.zeros((2, n, counts.max(), 3))
        for i, g in enumerate(contacts):
            padded[0, i, : g.n_contacts], padded[1, i, : g.n_contacts] = g.points, g.normals

        def run_batch():  # what compute_metrics_batch calls: one call per chunk of grasps
            ws = [wrench_module.wrench_space_batch(padded[0, i : i + 64], padded[1, i : i + 64], cfg.friction, cfg.edges,
                                                   obj.max_radius, center=obj.center_of_mass, counts=counts[i : i + 64])
                  for i in range(0, n, 64)]
            res["batch"] = [(e, v) for b in ws for e, v in zip(b.epsilon, b.volume)]

        def run_qt():
            res["qt"] = [wrench_module._hull_quality(f)[:2] for _, _, f, _ in sets]

        def run_qx():
            res["qx"] = [_qhull_default(f, tol)[:2] for _, _, f, tol in sets]

        times = {"one": np.inf, "batch": np.inf, "qt": np.inf, "qx": np.inf}
        for _ in range(args.repeats):
            for key, fn in (("one", run_one), ("batch", run_batch), ("qt", run_qt), ("qx", run_qx)):
                times[key] = min(times[key], best_of(fn, 1))
        closed = sum(real_closed(w, tol) is not None for w, k, _, tol in sets if w.shape[0] == 3 and k.all())
        ref = np.array(res["qx"])

        def agree(key):
            a = np.array(res[key])
            rel = np.abs(a - ref) / np.maximum(np.abs(ref), 1e-300)
            fc = np.mean((a[:, 0] > 0) == (ref[:, 0] > 0))
            return f"eps {np.max(rel[:, 0]):.1e}, volume {np.max(rel[:, 1]):.1e}, force closure agrees {fc:.0%}"

        k_dex = min(args.dexnet, n)
        t = time.perf_counter()
        dex = [_dexnet_epsilon(f, _qhull_default(f, tol)[2]) for _, _, f, tol in sets[:k_dex]]
        t_dex = (time.perf_counter() - t) / k_dex
        dex_rel = np.max(np.abs(np.array(dex) - ref[:k_dex, 0]) / np.maximum(ref[:k_dex, 0], 1e-300))
        per = {k: v / n * 1e3 for k, v in times.items()}
        rows.append(row(
            f"wrench hull alone (epsilon + volume), {label} x {args.edges} cone edges, 1 process",
            f"batches of 64 (wrench_space_batch) {per['batch']:.3f} ms/grasp, one grasp at a time {per['one']:.3f} ms "
            f"({closed}/{n} by the closed form); agreement with unjoggled Qx: batches {agree('batch')}; one at a time "
            f"{agree('one')}; joggled Qt {agree('qt')}",
            f"one at a time vs joggled qhull Qt x{per['qt'] / per['one']:.2f} ({per['qt']:.3f} ms), vs scipy-default "
            f"qhull Qx (GraspIt!-style) x{per['qx'] / per['one']:.2f} ({per['qx']:.3f} ms), vs Dex-Net-style per-facet "
            f"QP x{t_dex * 1e3 / per['one']:.0f} ({t_dex * 1e3:.0f} ms, {k_dex} grasps, epsilon within {dex_rel:.0e})",
            cmd,
        ))
    for line in rows:
        print(line)


if __name__ == "__main__":
    main()
