"""Goins trials/s on the nine built-in objects, and the runner's overhead over raw MuJoCo.

    .venv/bin/python benchmarks/bench_sim.py --quick
    .venv/bin/python benchmarks/bench_sim.py --part throughput --trials 10 --workers 2 [--baseline-rev REV]
    .venv/bin/python benchmarks/bench_sim.py --part study
    .venv/bin/python benchmarks/bench_sim.py --part overhead --rounds 4 [--baseline-rev REV]

throughput: ``simulate()`` end to end (worker pool start, scene builds, Parquet shards)
    on 13 fixed grasps per object (side grasps from four sides at 30/50/70 % height,
    palm 22 mm off the bounding box, and one from above); many are infeasible on the flat and
    wide objects, which costs ~1 ms each, so two rates are printed: all trials / wall time and
    executed (not infeasible) trials / the same wall time. The second is the one to compare with
    the >= 50 trials/s target. Besides wall time, the CPU seconds of the run (parent and worker
    processes) are printed as CPU-ms per executed trial: on a shared machine the wall rate is
    the CPU the others leave us, the CPU per trial is what the code costs.
    With ``--baseline-rev REV`` every object is run twice, with this checkout's library and
    with revision REV's (a temporary git worktree), each in a fresh subprocess, in alternating
    order, and the ratios of the rates and of CPU per trial are printed.
study: the seed study's workload of 5,220 shake tests: Fig. 2's 522 grasps drawn by
    ``grasplab.grasps.sample_grasps`` as the sample stage of ``grasplab reproduce goins`` draws
    them (object i of the nine with seed 1000 i, Fig. 2's count per object) x 10 trials through
    ``simulate()``, and then the 13 fixed grasps again in the same process, with the success
    share and the steps of held and of failed trials (held trials cost most: they run the whole
    shake).
overhead: the same trials (a) through ``run_trial`` and (b) replayed from a recording of the
    same trial with bare ``mj_step`` calls (``grasplab.sim.replay``: same model, same start
    state, same controls, ratchet limits and table flag per chunk, same number of steps; the
    final states are checked to be identical), alternated trial by trial in one process (each
    timed run follows an untimed recording run of the same trial, and the order of the two
    timed runs alternates), so machine load and caches treat both alike. Each trial is timed
    ``repeats`` (5) times both ways, by the thread's CPU time (``time.thread_time``: what the
    process itself spent, not the time other processes held the core) and by wall time. The
    figure is the ratio of the per-trial CPU minima (the least disturbed of the 5 runs: on a
    shared machine, other processes on the sibling hyperthread and in the caches still inflate
    CPU time by several per cent, unevenly); the ratios of CPU sums, of wall sums and of
    per-trial wall minima are printed beside it. With ``--baseline-rev REV`` the rounds
    alternate between this checkout's library and REV's, each round in a fresh subprocess.
The load average is printed with each figure, and the throughput part first measures how many
cores' worth of CPU the worker processes actually get (the machine is shared).
"""

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
import resource
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet  # noqa: F401  imported once here, not inside the first timed run

from grasplab.data import PAPER_COUNTS
from grasplab.geometry import BUILTIN_OBJECTS, builtin_object
from grasplab.geometry.transforms import quat_from_axis_angle, quat_mul
from grasplab.hands import Grasp, barrett_hand, read_grasps, write_grasps
from grasplab.sim import GoinsProtocol, Scene, read_results, replay, run_trial, simulate, trial_seed

from _baseline import SRC, add_baseline_argument, alternate, baseline_checkout, grasplab_location, run_in, short
from _timing import load

QUICK = {"objects": "soda_can,cracker_box", "trials": 2, "study_grasps": 18, "rounds": 1, "repeats": 2}
# Fig. 2 names the remote control "remote" (grasplab.data.PAPER_COUNTS).
PAPER_NAME = {"remote_control": "remote"}


def grasp_set(obj):
    """13 grasps: side grasps from -x, +x, -y, +y at 30/50/70 % height (palm 22 mm off the
    bounding box, spread 0) and one from above."""
    b = obj.bounds
    side = quat_from_axis_angle([0, 1, 0], np.pi / 2)  # approach along +x
    out = []
    for zf in (0.3, 0.5, 0.7):
        zc = b[0, 2] + zf * (b[1, 2] - b[0, 2])
        for k, yaw in enumerate((0.0, np.pi, np.pi / 2, -np.pi / 2)):
            d = np.array([np.cos(yaw), np.sin(yaw)])
            ext = abs(d[0]) * (b[1, 0] if d[0] > 0 else -b[0, 0]) + abs(d[1]) * (b[1, 1] if d[1] > 0 else -b[0, 1])
            p = -(ext + 0.022) * d
            out.append(Grasp(f"{obj.name}_side{k}_{zf}", obj.name, [p[0], p[1], zc],
                             quat_mul(quat_from_axis_angle([0, 0, 1], yaw), side)))
    out.append(Grasp(f"{obj.name}_top", obj.name, [0.0, 0.0, b[1, 2] + 0.022], quat_from_axis_angle([1, 0, 0], np.pi)))
    return out


def _burn(n):
    s = 0
    for i in range(n):
        s += i * i
    return s


def parallel_capacity(workers):
    """How many cores' worth of CPU ``workers`` processes get right now: the same pure-Python
    loop once in this process, then once in each of ``workers`` pool processes at the same
    time (a shared or throttled machine gives less than ``workers``)."""
    n = 3_000_000
    t0 = time.perf_counter()
    _burn(n)
    one = time.perf_counter() - t0
    with ProcessPoolExecutor(workers) as ex:
        list(ex.map(_burn, [1000] * workers))  # start the workers
        t0 = time.perf_counter()
        list(ex.map(_burn, [n] * workers))
        many = time.perf_counter() - t0
    return workers * one / many


def _cpu():
    """CPU seconds of this process and of its finished children (worker pools)."""
    me, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime


def run_object(name, trials, workers):
    """One object through ``simulate()``: a dict of wall seconds, CPU seconds and counts."""
    hand = barrett_hand()
    obj = builtin_object(name)
    out = tempfile.mkdtemp()
    c0 = _cpu()
    s = simulate(grasp_set(obj), hand, obj, out, trials=trials, workers=workers, batch_size=10)
    cpu = _cpu() - c0
    shutil.rmtree(out)
    return {"object": name, "seconds": s.seconds, "cpu": cpu, "total": s.new_trials,
            "executed": s.trials - s.infeasible, "success": s.success, "failure": s.failure,
            "infeasible": s.infeasible, "sim_error": s.sim_error, "grasplab": grasplab_location()}


def _report(label, runs):
    secs = sum(r["seconds"] for r in runs)
    cpu = sum(r["cpu"] for r in runs)
    ex = sum(r["executed"] for r in runs)
    tot = sum(r["total"] for r in runs)
    ok = sum(r["success"] for r in runs)
    print(f"{label}: {tot / secs:.1f} Goins trials/s (all), {ex / secs:.1f} executed trials/s ({ex} of {tot} "
          f"executed, {ok} successes, {secs:.1f} s wall); CPU {cpu:.1f} s = {cpu / ex * 1e3:.1f} CPU-ms per executed "
          f"trial, {load()}")
    return ex / secs, cpu / ex


def throughput(objects, trials, workers, rev=None):
    """The 13 fixed grasps per object through ``simulate()``; beside revision ``rev`` if given."""
    print(f"throughput, {trials} trials per grasp, {workers} workers, {load()}; "
          f"{workers} processes get {parallel_capacity(workers):.2f} cores' worth of CPU now")
    with baseline_checkout(rev) as base:
        if base is None:
            runs = []
            for name in objects:
                r = run_object(name, trials, workers)
                runs.append(r)
                print(f"  {name:15s} {r['seconds']:6.2f} s  executed {r['executed']:4d} "
                      f"({r['executed'] / r['seconds']:5.1f}/s)  success {r['success']}  failure {r['failure']}  "
                      f"infeasible {r['infeasible']}  sim_error {r['sim_error']}")
            _report("ALL", runs)
            return
        runs = {"now": [], "base": []}
        child = ["--part", "object", "--trials", str(trials), "--workers", str(workers)]
        for k, name in enumerate(objects):
            for which, src in alternate([("now", SRC), ("base", base)], k):
                r = run_in(src, __file__, [*child, "--object", name])
                runs[which].append(r)
                print(f"  {which:4s} {name:15s} {r['seconds']:6.2f} s  executed {r['executed']:4d}  success "
                      f"{r['success']}  failure {r['failure']}  infeasible {r['infeasible']}  sim_error "
                      f"{r['sim_error']}  CPU {r['cpu']:.2f} s", flush=True)
    rate_now, cpu_now = _report("NOW", runs["now"])
    rate_base, cpu_base = _report(f"BASELINE {short(rev)}", runs["base"])
    print(f"now/{short(rev)}: executed trials/s x{rate_now / rate_base:.2f}, CPU per executed trial "
          f"x{cpu_now / cpu_base:.2f}; {workers} processes get {parallel_capacity(workers):.2f} cores' worth of CPU "
          f"now, {load()}")


def study_counts(objects, total=None):
    """Grasps per object: Fig. 2's counts (the sample stage of ``reproduce goins``), scaled so
    that they sum to about ``total`` (at least 2 each) when it is given."""
    base = {o: PAPER_COUNTS.get(PAPER_NAME.get(o, o), 58) for o in objects}
    if total is None:
        return base
    scale = total / sum(base.values())
    return {o: max(2, round(c * scale)) for o, c in base.items()}


def study_grasps(counts, objects, cache=None):
    """Grasps drawn by ``sample_grasps`` as the sample stage of ``reproduce goins`` draws them:
    object i of ``counts`` (all nine, in order) with seed 1000 i (the study's seed 0), for the
    ``objects`` among them. Kept in ``cache`` (a grasp table) when given, and read from it when
    it exists."""
    from grasplab.grasps import sample_grasps  # the grasp layer; a baseline child never samples

    if cache is not None and cache.exists():
        return [g for g in read_grasps(cache) if g.object in objects]
    hand = barrett_hand()
    grasps = [g for i, (name, n) in enumerate(counts.items()) if name in objects
              for g in sample_grasps(builtin_object(name), hand, n, seed=1000 * i)]
    if cache is not None:
        cache.parent.mkdir(parents=True, exist_ok=True)
        write_grasps(grasps, cache)
    return grasps


def study(objects, trials, workers, total=None, cache=None):
    """``simulate()`` on the seed study's trials (522 sampled grasps x 10), object by object,
    then on the 13 fixed grasps x 9 objects of the throughput part, in this one process: trials/s,
    CPU per executed trial, and steps per held and per failed trial (a held trial runs to the end
    of the settle phase; a dropped one stops at the drop), from which the rate at another success
    share is projected (time in proportion to physics steps)."""
    grasps = study_grasps(study_counts(BUILTIN_OBJECTS, total), objects, cache)
    print(f"study: {len(grasps)} grasps x {trials} trials, {workers} workers, {load()}; "
          f"{workers} processes get {parallel_capacity(workers):.2f} cores' worth of CPU now")
    hand = barrett_hand()
    for label, sets in (("seed-study sample", {n: [g for g in grasps if g.object == n] for n in objects}),
                        ("13 fixed grasps", {n: grasp_set(builtin_object(n)) for n in objects})):
        secs = cpu = 0.0
        rows = []
        for name, gs in sets.items():
            if not gs:
                continue
            obj = builtin_object(name)
            out = tempfile.mkdtemp()
            c0 = _cpu()
            s = simulate(gs, hand, obj, out, trials=trials, workers=workers)
            cpu += _cpu() - c0
            secs += s.seconds
            rows.append(read_results(out)[["outcome", "steps"]])
            shutil.rmtree(out)
        df = pd.concat(rows)
        ran = df[df.outcome != "infeasible"]
        held, failed = ran[ran.outcome == "success"], ran[ran.outcome != "success"]
        share = len(held) / len(ran)
        mix = {s_: s_ * held.steps.mean() + (1 - s_) * failed.steps.mean() for s_ in (share, 0.72)}
        rate = len(ran) / secs
        print(f"{label}: {len(df)} trials in {secs:.1f} s wall ({len(df) / secs:.1f} trials/s), {len(ran)} executed: "
              f"**{rate:.1f} executed trials/s**, {cpu / len(ran) * 1e3:.1f} CPU-ms per executed trial; successes "
              f"{share:.0%}, steps per held trial {held.steps.mean():.0f}, per failed trial {failed.steps.mean():.0f}; "
              f"at the paper's 72 % successes the same physics would give about "
              f"{rate * mix[share] / mix[0.72]:.1f} executed trials/s; {load()}", flush=True)


def overhead_sums(rounds, round0=0, repeats=5):
    """Runner and replay times (CPU and wall sums, wall per-trial minima) over the trials of
    ``rounds`` rounds starting at ``round0``."""
    hand = barrett_hand()
    cases = []
    for name in ("soda_can", "water_bottle", "martini_glass", "cracker_box"):
        sc = Scene(hand, builtin_object(name))
        g = grasp_set(sc.obj)[4]  # side grasp from -x at 50 % height: feasible on all four
        cases.append((sc, g))
    res = {f"{k}_{w}": 0.0 for k in ("cpu", "wall", "min", "cpumin") for w in ("run", "raw")}
    res["steps"] = 0
    for r in range(round0, round0 + rounds):
        for sc, g in cases:
            for t in range(2):
                seed = trial_seed(r, g.id, t)
                rec = []
                run_trial(sc, g, GoinsProtocol(), t, seed, record=rec)  # untimed: the recording
                best = {"run": np.inf, "raw": np.inf}
                cbest = {"run": np.inf, "raw": np.inf}
                for k in range(repeats):
                    # every timed run follows a run of the same trial (warm caches); order alternates
                    for which in (("run", "raw") if k % 2 == 0 else ("raw", "run")):
                        c0, t0 = time.thread_time(), time.perf_counter()
                        if which == "run":
                            row = run_trial(sc, g, GoinsProtocol(), t, seed)
                            dt, dc = time.perf_counter() - t0, time.thread_time() - c0
                            end = sc.data.qpos.copy()
                        else:
                            n = replay(sc, rec)
                            dt, dc = time.perf_counter() - t0, time.thread_time() - c0
                            end_raw = sc.data.qpos.copy()
                        res[f"wall_{which}"] += dt
                        res[f"cpu_{which}"] += dc
                        best[which] = min(best[which], dt)
                        cbest[which] = min(cbest[which], dc)
                    steps = row["steps"] if isinstance(row, dict) else row.steps  # a baseline's row may be a dict
                    if n != steps or not np.array_equal(end, end_raw):
                        raise SystemExit(f"replay of {g.id}/{t} differs from the run: not like-for-like")
                for w in best:
                    res[f"min_{w}"] += best[w]
                    res[f"cpumin_{w}"] += cbest[w]
                res["steps"] += int(n) * repeats
    return res


def _overhead_line(label, r):
    c = r["cpumin_run"] / r["cpumin_raw"]
    print(f"{label}: runner {r['cpu_run']:.3f} s vs raw mj_step replay {r['cpu_raw']:.3f} s CPU, same {int(r['steps'])} "
          f"steps and states: ratio of per-trial CPU minima {c:.3f} ({(c - 1) * 100:.1f} % overhead), of CPU sums "
          f"{r['cpu_run'] / r['cpu_raw']:.3f}; wall: ratio of sums {r['wall_run'] / r['wall_raw']:.3f}, of per-trial "
          f"minima {r['min_run'] / r['min_raw']:.3f}; {load()}")


def overhead(rounds, repeats, rev=None):
    """Runner time over bare ``mj_step`` replay; beside revision ``rev`` (alternating rounds) if given."""
    print(f"overhead, {rounds} rounds x 4 grasps x 2 trials x {repeats} repeats, {load()}")
    with baseline_checkout(rev) as base:
        if base is None:
            _overhead_line("ALL", overhead_sums(rounds, repeats=repeats))
            return
        tot = {}
        for r in range(rounds):
            for which, src in alternate([("now", SRC), ("base", base)], r):
                res = run_in(src, __file__, ["--part", "overhead-round", "--rounds", str(r), "--repeats", str(repeats)])
                res.pop("grasplab")
                _overhead_line(f"  round {r} {which}", res)
                acc = tot.setdefault(which, dict.fromkeys(res, 0.0))
                for k, v in res.items():
                    acc[k] += v
    _overhead_line("NOW", tot["now"])
    _overhead_line(f"BASELINE {short(rev)}", tot["base"])
    print(f"now/{short(rev)}: runner CPU x{tot['now']['cpu_run'] / tot['base']['cpu_run']:.3f}, replay CPU "
          f"x{tot['now']['cpu_raw'] / tot['base']['cpu_raw']:.3f} (same trials), {load()}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3, help="(--part overhead) rounds of 4 grasps x 2 trials")
    ap.add_argument("--repeats", type=int, default=5, help="(--part overhead) timed runs of each trial, both ways")
    ap.add_argument("--part", choices=("throughput", "overhead", "all", "object", "overhead-round", "study"), default="all")
    ap.add_argument("--objects", default=",".join(BUILTIN_OBJECTS), help="(throughput, study) built-in objects")
    ap.add_argument("--study-grasps", type=int, default=None,
                    help="(--part study) total sampled grasps in Fig. 2's proportions (default Fig. 2's 522)")
    ap.add_argument("--cache", type=Path, default=None,
                    help="(--part study) keep the sampled grasp table here and reuse it in later runs")
    add_baseline_argument(ap)
    ap.add_argument("--quick", action="store_true", help=f"small sizes to check the script runs: {QUICK}")
    ap.add_argument("--object", default=None, help=argparse.SUPPRESS)  # --part object: one object, JSON on stdout
    a = ap.parse_args()
    if a.part == "object":
        print(json.dumps(run_object(a.object, a.trials, a.workers)))
        return
    if a.part == "overhead-round":  # one round (index --rounds), JSON on stdout
        print(json.dumps(dict(overhead_sums(1, round0=a.rounds, repeats=a.repeats), grasplab=grasplab_location())))
        return
    if a.quick:
        a.objects, a.trials, a.study_grasps = QUICK["objects"], QUICK["trials"], QUICK["study_grasps"]
        a.rounds, a.repeats = QUICK["rounds"], QUICK["repeats"]
    objects = tuple(a.objects.split(","))
    if a.part in ("throughput", "all"):
        throughput(objects, a.trials, a.workers, a.baseline_rev)
    if a.part in ("study", "all"):
        study(objects, a.trials, a.workers, a.study_grasps, a.cache)
    if a.part in ("overhead", "all"):
        overhead(a.rounds, a.repeats, a.baseline_rev)


if __name__ == "__main__":
    main()
