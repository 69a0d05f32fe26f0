"""Autograsp + all twelve metrics: grasps/s on the nine built-in objects (BarrettHand), with the
time split between closing, wrench hulls and the rest; and kinematic vs dynamic closing.

    .venv/bin/python benchmarks/bench_autograsp.py --quick
    .venv/bin/python benchmarks/bench_autograsp.py --grasps 200 --compare 0 --baseline-rev 09f0359
    .venv/bin/python benchmarks/bench_autograsp.py --no-throughput --compare 60

Grasps: per object, random approach directions (side grasps toward the object's axis at 20-80 %
of its height, 1 in 5 from above), random roll and spread; each hand is moved in along its
approach until the open hand is 2-10 mm from the object (bisection on AutoGrasper.clearance),
so every grasp is feasible and most touch. Generating them is not timed.
throughput: ``compute_grasp_metrics`` on those grasps, object by object, in one process; with
``--baseline-rev REV`` it runs in fresh subprocesses with this checkout's library and with
revision REV's (a temporary git worktree), alternating, ``--rounds`` times each.
compare: K grasps per object (all nine built-ins by default) closed (a) kinematically and (b) by
the simulator's closing (grasplab.sim.trial's closing loop, unchanged; gravity off) in three
set-ups: "free" (object free with mass x 1e4: the fingers still push it), "pinned" (object held
in place by a huge damping on its free joint) and "rigid" (object and the virtual arm held, so
only the finger closing rules differ). Distributions (median, mean, 90th percentile, max; per
finger) of the contact-point distance (each dynamic contact, taken on the object's surface, to
the nearest kinematic contact of the same link), of the closing-joint differences, and counts of
links that touch in only one of the two closings.
"""

import argparse
import json
import time

import numpy as np

import grasplab.metrics.compute as C
import grasplab.metrics.wrench as W
import grasplab.sim.autograsp as AG
from grasplab.geometry import BUILTIN_OBJECTS, builtin_object
from grasplab.geometry.transforms import quat_from_axis_angle, quat_mul, quat_rotate
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim import GoinsProtocol, Scene
from grasplab.sim.autograsp import AutoGrasper
from grasplab.sim.trial import _Runner

from _baseline import SRC, add_baseline_argument, alternate, baseline_checkout, grasplab_location, run_in, short
from _timing import clocked, load, row

try:
    from grasplab.grasps import compute_grasp_metrics
except ImportError:  # a baseline revision without the grasps layer keeps it in experiments/
    from grasplab.experiments.grasp_metrics import compute_grasp_metrics
try:
    import grasplab.sim.autograsp.closing as autograsp_closing
except ImportError:  # a baseline revision with autograsp in one module (its _SECANT_CLIP)
    autograsp_closing = None

QUICK = {"grasps": 20, "compare": 2}


def grasp_set(obj, ag, n, rng):
    b = obj.bounds
    cands = []
    for i in range(n):
        roll, spread = rng.uniform(-np.pi, np.pi), rng.uniform(0.0, np.pi)
        if rng.random() < 0.2:
            q = quat_mul(quat_from_axis_angle([1, 0, 0], np.pi), quat_from_axis_angle([0, 0, 1], roll))
            target = np.array([0.0, 0.0, b[1, 2]])
        else:
            yaw = rng.uniform(-np.pi, np.pi)
            q = quat_mul(quat_from_axis_angle([0, 0, 1], yaw),
                         quat_mul(quat_from_axis_angle([0, 1, 0], np.pi / 2), quat_from_axis_angle([0, 0, 1], roll)))
            target = np.array([0.0, 0.0, b[0, 2] + rng.uniform(0.2, 0.8) * (b[1, 2] - b[0, 2])])
        cands.append((target, q, spread, rng.uniform(0.002, 0.010)))
    approach = np.array([quat_rotate(q, [0, 0, 1]) for _, q, _, _ in cands])
    lo, hi = np.zeros(n), np.full(n, 0.35)
    for _ in range(14):  # smallest standoff whose open hand clears the object by the gap
        mid = (lo + hi) / 2
        poses = [(t - s * a, q, sp, None) for (t, q, sp, _), s, a in zip(cands, mid, approach)]
        ok = ag.clearance(poses) >= np.array([c[3] for c in cands])
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid)
    return [Grasp(f"{obj.name}_{i}", obj.name, t - s * a, q, spread=sp)
            for i, ((t, q, sp, _), s, a) in enumerate(zip(cands, hi, approach))]


def throughput(n: int) -> dict:
    """``compute_grasp_metrics`` on ``n`` grasps per built-in object: seconds in all and per part.

    The wrench hulls are timed through ``wrench_space_batch`` and the closed-form three-contact
    hulls counted where the library has them (a baseline revision may not).
    """
    hand = barrett_hand()
    hull_t = [0.0]
    orig = getattr(C, "wrench_space_batch", None)
    closed_form = getattr(W, "three_cone_quality_batch", None)
    tries = [0, 0]  # three-contact hulls tried by the closed form, and solved by it

    def counted(cones, tolerance):
        res = closed_form(cones, tolerance)
        tries[0] += cones.shape[0]
        tries[1] += int(res[2].sum())
        return res

    if orig is not None:
        C.wrench_space_batch = clocked(orig, hull_t)
    if closed_form is not None:
        W.three_cone_quality_batch = counted
    tot = close_t = hull_all = 0.0
    count = complete = 0
    print(f"throughput: {n} grasps per object, 1 process, {load()}")
    try:
        for name in BUILTIN_OBJECTS:
            obj = builtin_object(name)
            ag = AutoGrasper(hand, obj)
            gs = grasp_set(obj, ag, n, np.random.default_rng(0))
            close_t_obj = [0.0]
            ag.close_many = clocked(ag.close_many, close_t_obj)
            hull_t[0] = 0.0
            t0 = time.perf_counter()
            df = compute_grasp_metrics(gs, hand, obj, grasper=ag)
            tt = time.perf_counter() - t0
            tc = close_t_obj[0]
            ok = int((df.metrics_reason == "").sum())
            print(f"  {name:15s} {n / tt:6.0f} grasps/s  closing {tc / n * 1e3:.2f} ms  hull {hull_t[0] / n * 1e3:.2f} ms"
                  f"  rest {(tt - tc - hull_t[0]) / n * 1e3:.2f} ms  complete {ok}/{n}")
            tot += tt
            close_t += tc
            hull_all += hull_t[0]
            count += n
            complete += ok
    finally:
        if orig is not None:
            C.wrench_space_batch = orig
        if closed_form is not None:
            W.three_cone_quality_batch = closed_form
    print(f"three-contact wrench hulls: {tries[0]}, by the closed form {tries[1]} (others: qhull)")
    print(f"ALL: {count / tot:.0f} grasps/s ({count} grasps, {complete} with all twelve metrics); per grasp "
          f"{tot / count * 1e3:.2f} ms = closing {close_t / count * 1e3:.2f} ms ({close_t / tot:.0%}) + wrench hulls "
          f"{hull_all / count * 1e3:.2f} ms ({hull_all / tot:.0%}) + rest {(tot - close_t - hull_all) / count * 1e3:.2f} ms"
          f"; {load()}")
    return {"grasps": count, "seconds": tot, "closing": close_t, "hulls": hull_all, "complete": complete,
            "closed_form": tries, "grasplab": grasplab_location()}


def throughput_rows(n: int, rounds: int, rev: str | None, cmd: str) -> None:
    """Throughput of this checkout (and of revision ``rev``, alternating) as a BENCHMARKS.md row."""
    runs: dict[str, list[dict]] = {"now": [], "base": []}
    with baseline_checkout(rev) as base:
        if base is None:
            runs["now"].append(throughput(n))
        else:
            child = ["--child-throughput", "--grasps", str(n)]
            for r in range(rounds):
                for label, src in alternate([("now", SRC), ("base", base)], r):
                    runs[label].append(run_in(src, __file__, child))
                    res = runs[label][-1]
                    print(f"# round {r} {label}: {res['grasps'] / res['seconds']:.0f} grasps/s; {load()}", flush=True)
    rates = [x["grasps"] / x["seconds"] for x in runs["now"]]
    last = runs["now"][-1]
    per = {k: last[k] / last["grasps"] * 1e3 for k in ("seconds", "closing", "hulls")}
    value = (f"**{' and '.join(f'{r:.0f}' for r in rates)} grasps/s** (target 200 "
             f"{'met' if min(rates) >= 200 else 'NOT met'}); per grasp {per['seconds']:.2f} ms = closing "
             f"{per['closing']:.2f} ms + wrench hulls {per['hulls']:.2f} ms + rest "
             f"{per['seconds'] - per['closing'] - per['hulls']:.2f} ms; {last['complete']} of {last['grasps']} grasps "
             f"with all twelve metrics")
    ratio = ""
    if runs["base"]:
        base_rates = [x["grasps"] / x["seconds"] for x in runs["base"]]
        ratio = (f"x{sum(rates) / sum(base_rates):.2f} vs {short(rev)} "
                 f"({' and '.join(f'{r:.0f}' for r in base_rates)} grasps/s)")
    figure = f"autograsp + 12 metrics, BarrettHand, 9 built-ins x {n} random approach-to-contact grasps, 1 process"
    print(row(figure, value, ratio, cmd))


MODES = {
    "free": "object free, mass x 1e4",
    "pinned": "object held in place, hand on its arm servo",
    "rigid": "object and arm held in place (closing rules alone)",
}


def _stats(a) -> str:
    a = np.asarray(a, dtype=float)
    if a.size == 0:
        return "n 0"
    return (f"median {np.median(a):.1f}, mean {np.mean(a):.1f}, p90 {np.percentile(a, 90):.1f}, max {np.max(a):.1f} "
            f"(n {a.size})")


def _dynamic_close(scene, runner_cls, proto, obj, g, hand, mode):
    """The simulator's own closing (sim.trial's closing loop, gravity off) of one grasp; the
    object (and, in "rigid", the arm) held in place by a huge damping on its dofs, which the
    implicit integrator takes exactly. Returns object-frame contacts (link, point on the object
    surface), final closing joints, palm and object displacement [m], and an error or ""."""
    m, d = scene.model, scene.data
    jv = hand.joint_values(g.spread, g.preshape)
    spread_ctrl = np.array([jv.get(s.joint, 0.0) for s in hand.spread])
    m.opt.gravity[:] = 0.0
    scene.place(obj.rest_pos, obj.rest_quat, g.position, g.quaternion, jv, spread_ctrl,
                mass_scale=1e4 if mode == "free" else 1.0)
    damping = m.dof_damping.copy()
    if mode in ("pinned", "rigid"):
        m.dof_damping[scene.obj_vadr:scene.obj_vadr + 6] = 1e9
    if mode == "rigid":
        m.dof_damping[scene.arm_vadr] = 1e9
    palm0, obj0 = d.xpos[scene.palm_body].copy(), d.xpos[scene.obj_body].copy()
    err = ""
    try:
        runner_cls(scene, proto).close()
    except Exception as exc:  # the runner's health check (e.g. penetration beyond its limit)
        err = str(exc) or type(exc).__name__
    finally:
        m.dof_damping[:] = damping
    rot, pos = d.xmat[scene.obj_body].reshape(3, 3), d.xpos[scene.obj_body]
    contacts = []
    for i in range(d.ncon):
        g1, g2 = d.contact.geom[i]
        if scene.is_hand_geom[g1] and scene.is_obj_geom[g2]:
            hg, side = g1, 1.0  # the object is geom2: its surface point is pos + n dist / 2
        elif scene.is_hand_geom[g2] and scene.is_obj_geom[g1]:
            hg, side = g2, -1.0
        else:
            continue
        n = d.contact.frame[i, :3]
        surf = d.contact.pos[i] + side * 0.5 * d.contact.dist[i] * n  # MuJoCo's pos is mid-penetration
        link = m.body(m.geom_bodyid[hg]).name.split("/", 1)[1]
        contacts.append((link, rot.T @ (surf - pos)))
    q = d.qpos[scene.close_qadr].copy()
    return contacts, q, float(np.linalg.norm(d.xpos[scene.palm_body] - palm0)), float(np.linalg.norm(d.xpos[scene.obj_body] - obj0)), err


def compare(k, names, modes):
    """Kinematic (autograsp) vs dynamic (the simulator's closing) contacts of the same grasps."""
    hand = barrett_hand()
    proto = GoinsProtocol(gravity=(0.0, 0.0, 0.0))
    fingers = [f for f, _ in hand.fingers]
    print(f"compare: {k} grasps per object on {len(names)} objects, {load()}")
    closed = []
    for name in names:
        obj = builtin_object(name)
        ag = AutoGrasper(hand, obj)
        gs = grasp_set(obj, ag, k, np.random.default_rng(1))
        closed.append((name, obj, [(g, r) for g, r in zip(gs, ag.close_many(gs)) if r.feasible]))
    for mode in modes:
        dist, dist_f = [], {f: [] for f in fingers}
        dq_all, dq_touch = [], []
        both = kin_only = dyn_only = errors = used = 0
        palm, objm = [], []
        for name, obj, pairs in closed:
            scene = Scene(hand, obj)
            for g, r in pairs:
                contacts, q, dp, do, err = _dynamic_close(scene, _Runner, proto, obj, g, hand, mode)
                dq = np.abs(q - r.joint_values)
                dq_all.append(dq)
                if err:
                    errors += 1
                    continue
                if len(r.fingers_in_contact) < 2:
                    continue
                used += 1
                dq_touch.append(dq)
                palm.append(dp)
                objm.append(do)
                kin = r.merged()
                kl = {}
                for p, link in zip(kin.points, kin.links):
                    kl.setdefault(link, []).append(p)
                dl = {}
                for link, p in contacts:
                    dl.setdefault(link, []).append(p)
                for link in set(kl) | set(dl):
                    if link in kl and link in dl:
                        both += 1
                        near = [float(np.min(np.linalg.norm(np.array(kl[link]) - p, axis=1))) for p in dl[link]]
                        dist += near
                        f = hand.finger_of(link)
                        if f in dist_f:
                            dist_f[f] += near
                    elif link in kl:
                        kin_only += 1
                    else:
                        dyn_only += 1
        dq_t = np.degrees(np.array(dq_touch)).reshape(-1, len(hand.closing))
        dq_a = np.degrees(np.array(dq_all)).reshape(-1, len(hand.closing))
        mm = np.array(dist) * 1e3
        print(f"\n[{mode}] {MODES[mode]}: {used} grasps with >= 2 fingers touching kinematically "
              f"({len(dq_a)} feasible grasps, {errors} stopped by the simulator's health check); {load()}")
        print(f"  contact distance, each dynamic contact to the nearest kinematic one of its link [mm]: {_stats(mm)}")
        for f in fingers:
            print(f"    {f}: {_stats(np.array(dist_f[f]) * 1e3)}")
        print(f"  links touching in both {both}, only kinematically {kin_only}, only dynamically {dyn_only}")
        for j, c in enumerate(hand.closing):
            print(f"  |dq| {c.joint} [deg]: touching grasps {_stats(dq_t[:, j])}; all feasible {_stats(dq_a[:, j])}")
        prox = [j for j, c in enumerate(hand.closing) if c.joint.endswith("prox")]
        dist_j = [j for j, c in enumerate(hand.closing) if c.joint.endswith("dist")]
        print(f"  |dq| proximal [deg]: {_stats(dq_t[:, prox].ravel())}; distal: {_stats(dq_t[:, dist_j].ravel())}")
        print(f"  palm moved [mm]: {_stats(np.array(palm) * 1e3)}; object moved [mm]: {_stats(np.array(objm) * 1e3)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=200, help="grasps per object for the throughput")
    ap.add_argument("--compare", type=int, default=5, help="grasps per object for kinematic vs dynamic (0: skip)")
    ap.add_argument("--objects", default=",".join(BUILTIN_OBJECTS), help="objects for the comparison")
    ap.add_argument("--modes", default="free,pinned,rigid", help=f"comparison modes among {', '.join(MODES)}")
    ap.add_argument("--no-throughput", action="store_true")
    ap.add_argument("--no-closed-form", action="store_true",
                    help="every wrench hull through qhull (the closed-form three-contact hull switched off)")
    ap.add_argument("--secant-clip", type=float, default=None,
                    help="autograsp's limit on a secant step toward contact, in conservative steps (default 16)")
    add_baseline_argument(ap)
    ap.add_argument("--rounds", type=int, default=2, help="alternating rounds (with --baseline-rev)")
    ap.add_argument("--quick", action="store_true", help=f"small sizes to check the script runs: {QUICK}")
    ap.add_argument("--child-throughput", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.quick:
        a.grasps, a.compare, a.rounds = QUICK["grasps"], min(a.compare, QUICK["compare"]), 1
    if a.secant_clip is not None:  # a module global, read at every closing step
        if autograsp_closing is not None:
            autograsp_closing.SECANT_CLIP = a.secant_clip
        else:
            AG._SECANT_CLIP = a.secant_clip
    if a.no_closed_form:
        W.three_cone_quality = lambda *args, **kw: None
        W.three_cone_quality_batch = lambda cones, tol: (np.full(len(cones), np.nan), np.full(len(cones), np.nan),
                                                         np.zeros(len(cones), dtype=bool))
    if a.child_throughput:
        print(json.dumps(throughput(a.grasps)))
        return
    flags = " ".join(arg for arg in ("--quick" if a.quick else f"--grasps {a.grasps}",
                                     "--compare 0" if not a.compare else "",
                                     "--no-closed-form" if a.no_closed_form else "",
                                     f"--secant-clip {a.secant_clip:g}" if a.secant_clip is not None else "",
                                     f"--baseline-rev {a.baseline_rev}" if a.baseline_rev else "") if arg)
    if not a.no_throughput:
        throughput_rows(a.grasps, a.rounds, a.baseline_rev, f".venv/bin/python benchmarks/bench_autograsp.py {flags}")
    if a.compare:
        compare(a.compare, a.objects.split(","), a.modes.split(","))


if __name__ == "__main__":
    main()
