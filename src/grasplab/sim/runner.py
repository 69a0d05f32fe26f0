"""Run many trials: batches in worker processes (or Ray), Parquet shards, resume.

Results folder layout::

    RESULTS/run.json          what was run (format version, hand, object, protocol, seed, trials)
    RESULTS/shard-*.parquet   trial rows, one shard per finished batch (written atomically)

A killed run loses at most the batches in flight; ``resume=True`` skips every
(grasp_id, trial) already in a shard, so nothing is repeated or duplicated. A trial's seed
depends only on (run seed, grasp id, trial index), and every trial starts from a freshly
reset scene, so rows are bit-identical whichever process runs them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
import uuid
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np

import grasplab
from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.hands import Grasp, Hand
from grasplab.sim.protocols import get_protocol
from grasplab.sim.ray_backend import run_ray
from grasplab.sim.scene import Scene, SceneParams
from grasplab.sim.trial import TRIAL_COLUMNS, run_trial, trial_seed

__all__ = ["SimulationSummary", "simulate", "read_results", "run_batch", "RESULTS_FORMAT_VERSION"]

RESULTS_FORMAT_VERSION = 1
_SCENES: dict = {}


@dataclass(frozen=True)
class SimulationSummary:
    """What a run did. Rates are over trials that ran (excluding infeasible and sim_error)."""

    trials: int
    new_trials: int
    success: int
    failure: int
    infeasible: int
    sim_error: int
    success_rate: float
    grasps: int
    good_grasps: int
    seconds: float
    trials_per_second: float
    out: str


def _scene_key(hand: Hand, obj: ObjectModel, params: SceneParams) -> tuple:
    """A key equal for equal inputs, also across pickling (each batch sent to a worker
    arrives as new objects, so ``id`` would miss the cache every batch)."""
    h = hashlib.sha1()
    for a in (obj.mass, obj.com, obj.inertia, obj.rest_pos, obj.rest_quat, obj.friction, *obj.parts):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return (hand, obj.name, h.hexdigest(), params)


def _scene(hand: Hand, obj: ObjectModel, params: SceneParams) -> Scene:
    key = _scene_key(hand, obj, params)
    sc = _SCENES.get(key)
    if sc is None:
        _SCENES.clear()  # one scene per worker at a time
        sc = _SCENES[key] = Scene(hand, obj, params)
    return sc


def run_batch(hand: Hand, obj: ObjectModel, scene_params: SceneParams, protocol, seed: int,
              work: list[tuple[Grasp, int]]) -> list[dict]:
    """Run (grasp, trial) pairs in this process; the unit of work for every backend."""
    sc = _scene(hand, obj, scene_params)
    rows = []
    version = f"grasplab {grasplab.__version__}"
    for grasp, trial in work:
        row = run_trial(sc, grasp, protocol, trial, trial_seed(seed, grasp.id, trial))
        row["version"] = version
        rows.append(row)
    return rows


def _mp_context():
    """fork where the platform has it (no re-import of the caller's script, fast start; MuJoCo
    starts no threads of its own), spawn elsewhere."""
    import multiprocessing

    return get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")


def _write_shard(rows: list[dict], out: Path) -> Path:
    import pandas as pd

    df = pd.DataFrame(rows, columns=list(TRIAL_COLUMNS) + ["version"])
    path = out / f"shard-{time.strftime('%Y%m%d%H%M%S')}-{uuid.uuid4().hex[:8]}.parquet"
    tmp = path.with_suffix(".tmp")
    df.to_parquet(tmp, index=False)
    os.replace(tmp, path)
    return path


def read_results(out: str | Path):
    """All trial rows of a results folder as a DataFrame sorted by (grasp_id, trial)."""
    import pandas as pd

    out = Path(out)
    shards = sorted(out.glob("shard-*.parquet"))
    if not shards:
        return pd.DataFrame(columns=list(TRIAL_COLUMNS) + ["version"])
    df = pd.concat([pd.read_parquet(s) for s in shards], ignore_index=True)
    return df.sort_values(["grasp_id", "trial"], kind="stable").reset_index(drop=True)


def _manifest(hand, obj, protocol, scene_params, seed, trials) -> dict:
    def clean(v):
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if isinstance(v, np.generic):
            return v.item()
        return v

    hand_fields = {f.name: getattr(hand, f.name) for f in dataclasses.fields(hand)
                   if f.name not in ("closing", "spread", "fingers")}
    return clean({
        "format_version": RESULTS_FORMAT_VERSION,
        "grasplab_version": grasplab.__version__,
        "hand": hand.name, "hand_params": hand_fields,
        "object": obj.name, "object_source": obj.source, "object_mass": obj.mass,
        "protocol": protocol.to_dict(), "scene": scene_params.to_dict(),
        "seed": int(seed), "trials": int(trials),
    })


def simulate(
    grasps: list[Grasp],
    hand: Hand,
    obj: ObjectModel,
    out: str | Path,
    protocol="goins",
    trials: int | None = None,
    seed: int = 0,
    workers: int | None = None,
    resume: bool = False,
    batch_size: int = 20,
    scene_params: SceneParams = SceneParams(),
    backend: str = "local",
    address: str | None = None,
    progress=None,
) -> SimulationSummary:
    """Simulate every grasp ``trials`` times and store one row per trial under ``out``.

    Args:
        grasps: the grasps (their ``object`` must name ``obj``).
        hand, obj: the hand and the object.
        out: results folder (created).
        protocol: "goins", "morales", or a protocol object.
        trials: trials per grasp (default: the protocol's, 10 for Goins, 12 for Morales).
        seed: run seed; each trial's seed derives from it, the grasp id and the trial index.
        workers: processes (default: all cores; 1 runs in this process).
        resume: continue a run in ``out``, skipping finished trials; without it a folder
            that already holds shards is an error.
        batch_size: trials per batch (= per shard).
        scene_params: simulation settings.
        backend: "local" (processes) or "ray" (``address`` of a cluster, or None for local Ray).
        progress: optional callable(done_trials, total_trials) called after each batch.

    Returns:
        The summary over all rows in ``out`` (new and resumed).

    Raises:
        SimError: bad arguments, a folder holding another run, or an unknown backend.
    """
    if isinstance(protocol, str):
        protocol = get_protocol(protocol)
    trials = protocol.trials if trials is None else int(trials)
    if trials < 1 or batch_size < 1:
        raise SimError("trials and batch_size must be >= 1")
    if backend not in ("local", "ray"):
        raise SimError(f"unknown backend {backend!r}; valid: local, ray")
    ids = [g.id for g in grasps]
    if len(set(ids)) != len(ids):
        raise SimError("grasp ids must be unique")
    wrong = sorted({g.object for g in grasps} - {obj.name})
    if wrong:
        raise SimError(f"grasps name objects {wrong} but the object simulated is {obj.name!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    manifest = _manifest(hand, obj, protocol, scene_params, seed, trials)
    mpath = out / "run.json"
    existing = read_results(out)
    if len(existing) and not resume:
        raise SimError(f"{str(out)!r} already holds results; pass resume=True to continue, or use a new folder")
    if mpath.exists() and resume:
        old = json.loads(mpath.read_text())
        keys = ("format_version", "hand", "object", "protocol", "scene", "seed", "trials", "hand_params")
        diff = [k for k in keys if old.get(k) != manifest.get(k)]
        if diff:
            raise SimError(f"{str(out)!r} holds a different run (differs in {', '.join(diff)}); use a new folder")
    mpath.write_text(json.dumps(manifest, indent=1))
    done = set(zip(existing["grasp_id"].astype(str), existing["trial"].astype(int))) if len(existing) else set()
    todo = [(g, t) for g in grasps for t in range(trials) if (g.id, t) not in done]
    batches = [todo[i:i + batch_size] for i in range(0, len(todo), batch_size)]
    total = len(grasps) * trials
    t0 = time.perf_counter()
    n_done = len(done)
    if workers is None:
        workers = os.cpu_count() or 1
    workers = max(1, min(int(workers), len(batches) or 1))

    tally = _Tally.of(existing)

    def finished(rows):
        nonlocal n_done
        _write_shard(rows, out)
        tally.add(rows)
        n_done += len(rows)
        if progress is not None:
            progress(n_done, total)

    if backend == "ray":
        run_ray(run_batch, hand, obj, scene_params, protocol, seed, batches, finished, address=address, workers=workers)
    elif workers == 1:
        for b in batches:
            finished(run_batch(hand, obj, scene_params, protocol, seed, b))
    else:
        with ProcessPoolExecutor(max_workers=workers, mp_context=_mp_context()) as ex:
            pending = set()
            it = iter(batches)
            for b in it:
                pending.add(ex.submit(run_batch, hand, obj, scene_params, protocol, seed, b))
                if len(pending) >= 2 * workers:
                    break
            while pending:
                fin, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in fin:
                    finished(f.result())
                    nxt = next(it, None)
                    if nxt is not None:
                        pending.add(ex.submit(run_batch, hand, obj, scene_params, protocol, seed, nxt))
    seconds = time.perf_counter() - t0
    return tally.summary(out, protocol, new_trials=len(todo), seconds=seconds)


class _Tally:
    """Outcome counts per grasp, kept as batches finish, so that :func:`simulate` need not
    read its shards back for the summary (that read cost ~70 ms per run of 13 shards, in the
    parent process, which shares the cores with the workers)."""

    def __init__(self):
        self.grasps: dict[str, list[int]] = {}  # grasp id -> [successes, failures]
        self.counts = {o: 0 for o in ("success", "failure", "infeasible", "sim_error")}
        self.trials = 0

    @classmethod
    def of(cls, df) -> "_Tally":
        t = cls()
        if len(df):
            t.add(df[["grasp_id", "outcome"]].to_dict("records"))
        return t

    def add(self, rows) -> None:
        for r in rows:
            o = r["outcome"]
            self.counts[o] = self.counts.get(o, 0) + 1
            self.trials += 1
            g = self.grasps.setdefault(str(r["grasp_id"]), [0, 0])
            if o == "success":
                g[0] += 1
            elif o == "failure":
                g[1] += 1

    def summary(self, out, protocol, new_trials: int, seconds: float) -> SimulationSummary:
        s, f = self.counts["success"], self.counts["failure"]
        good = sum(1 for ok, bad in self.grasps.values() if ok + bad and ok / (ok + bad) >= protocol.good_threshold)
        return SimulationSummary(
            trials=self.trials, new_trials=int(new_trials), success=s, failure=f,
            infeasible=self.counts["infeasible"], sim_error=self.counts["sim_error"],
            success_rate=s / (s + f) if s + f else float("nan"), grasps=len(self.grasps), good_grasps=good,
            seconds=float(seconds), trials_per_second=new_trials / seconds if seconds > 0 else float("nan"),
            out=str(out),
        )


def summarize(out, protocol, new_trials: int = 0, seconds: float = 0.0) -> SimulationSummary:
    """Summary of the rows in a results folder (what :func:`simulate` returns, read from disk)."""
    return _Tally.of(read_results(out)).summary(out, protocol, new_trials=new_trials, seconds=seconds)
