"""`grasplab reproduce morales`: the Morales study end to end in simulation (docs/reproduce.md).

:func:`reproduce_morales` runs its stages through a :class:`~grasplab.experiments.stages.StageRunner`
in ``out_dir``, each cached so that ``resume`` skips what is finished:

1. ``synthesize`` → ``configurations.csv``: per condition, every object (its material) seen
   from above (ray-cast camera), its grips synthesised for the hand with the condition's
   fingertips (``grasplab.grasps.planar``), one row per configuration with the nine features;
2. ``select`` → ``selected.csv``: the most representative configurations per object and
   condition (:func:`representative`);
3. ``simulate`` → ``sim/<condition>/<object>/``: 12 Morales-protocol executions of every
   selected configuration (resumable shards; ``sim/done.json`` marks the stage finished);
4. ``tables`` → ``experience_<condition>.csv``: one row per execution with a class (the
   ordinal tables, ``grasplab analyze --class-column class --group configuration`` reads them);
5. ``analysis`` → ``analysis.json``: Table 1, Table 2 per condition, Fig. 6 per condition,
   Fig. 7 on light/high;
6. ``report`` → ``report.html``, ``table1.csv``, ``table2.csv``, ``fig6.csv``, ``fig7.csv``,
   ``verdicts.csv`` and ``summary.json`` (``verdicts``, ``table1``, ``table2``, ``fig6``,
   ``fig7``, ``settings``, ``timings``).
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.cluster import KMeans

from grasplab.analysis.ordinal import OrdinalSettings, table2
from grasplab.data.ordinal import ordinal_from_frame, ordinal_from_trials
from grasplab.errors import GraspLabError
from grasplab.evaluate import random_baseline
from grasplab.evaluate.ordinal_curve import ordinal_learning_curve
from grasplab.experiments.morales.paper import CLASSES
from grasplab.experiments.morales.plan import CONDITION_SETTINGS, MoralesPlan, plan_morales
from grasplab.experiments.morales.report import write_morales_report
from grasplab.experiments.stages import StageRunner
from grasplab.geometry import builtin_object
from grasplab.grasps.planar import FEATURE_NAMES, SynthesisSettings, grip_table, synthesize
from grasplab.hands import Grasp, barrett_hand
from grasplab.hands.fingertips import with_fingertip_friction
from grasplab.learn.ordinal import TunedVotingKNN, zscore
from grasplab.perception.camera import Camera, Presentation, raycast_view
from grasplab.search.explore import ExplorationSettings, exploration_study
from grasplab.sim import MoralesProtocol, SceneParams, read_results, simulate
from grasplab.util import Progress, atomic_write, write_json

__all__ = ["FEATURES", "condition_object", "representative", "reproduce_morales", "slug"]

#: The nine feature columns of a planar grip table.
FEATURES = tuple(f"feature_{n}" for n in FEATURE_NAMES)


def slug(condition: str) -> str:
    """``light/high`` -> ``light_high`` (a folder or file name)."""
    return condition.replace("/", "_")


def condition_object(shape: str, condition: str):
    """The built-in ``<shape>_<material>`` of the condition (light: wood, heavy: aluminium)."""
    return builtin_object(f"{shape}_{CONDITION_SETTINGS[condition][0]}")


def condition_hand(condition: str):
    """The BarrettHand with the condition's fingertip friction."""
    return with_fingertip_friction(barrett_hand(), CONDITION_SETTINGS[condition][1])


def representative(configs: pd.DataFrame, n: int, seed: int) -> pd.DataFrame:
    """The ``n`` most representative configurations: k-means on the z-scored features, the one
    nearest each centroid (all of them when there are n or fewer), in table order."""
    if len(configs) <= n:
        return configs
    X = configs[list(FEATURES)].to_numpy(float)
    mean, scale = zscore(X)
    Z = (X - mean) / scale
    km = KMeans(n_clusters=n, n_init=10, random_state=seed).fit(Z)
    picks = sorted({int(np.argmin(((Z - c) ** 2).sum(axis=1) + 1e9 * (km.labels_ != k)))
                    for k, c in enumerate(km.cluster_centers_)})
    return configs.iloc[picks]


def _synthesize(plan: MoralesPlan) -> pd.DataFrame:
    """Every configuration of every object, per condition (its material and fingertips)."""
    parts = []
    for c in plan.conditions:
        hand = condition_hand(c)
        for o in plan.objects:
            obj = condition_object(o, c)
            view = raycast_view(obj, Camera(), Presentation(), seed=plan.seed)
            df = grip_table(synthesize(view, hand, SynthesisSettings()), obj.name, Presentation().pose(obj))
            parts.append(df.assign(condition=c, shape=o))
    return pd.concat(parts, ignore_index=True)


def _select(plan: MoralesPlan, configs: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for c in plan.conditions:
        for o in plan.objects:
            mine = configs[(configs["condition"] == c) & (configs["shape"] == o)].reset_index(drop=True)
            kept = representative(mine, plan.per_object, plan.seed)
            # grip ids repeat across objects: the configuration id names its object
            rows.append(kept.assign(grasp_id=o + "/" + kept["grasp_id"].astype(str)))
    return pd.concat(rows, ignore_index=True)


def _simulate(plan: MoralesPlan, selected: pd.DataFrame, sim: Path, resume: bool, progress) -> dict:
    total, done = len(selected) * plan.executions, 0
    for c in plan.conditions:
        hand = condition_hand(c)
        protocol = MoralesProtocol(trials=plan.executions)  # hand-object friction: the hand's fingertips
        for o in plan.objects:
            rows = selected[(selected["condition"] == c) & (selected["shape"] == o)]
            grasps = [Grasp.from_row(r) for r in rows.to_dict("records")]
            if not grasps:
                continue

            def cb(_stage, n, _total, before=done):
                if progress is not None:
                    progress("trials", before + n, total)

            simulate(grasps, hand, condition_object(o, c), sim / slug(c) / o, protocol=protocol,
                     trials=plan.executions, seed=plan.seed, workers=plan.workers, resume=resume, progress=cb)
            done += len(grasps) * plan.executions
    counts = {c: int(sum(len(read_results(sim / slug(c) / o)) for o in plan.objects
                         if (sim / slug(c) / o).exists())) for c in plan.conditions}
    write_json(sim / "done.json", counts)
    return counts


def _tables(plan: MoralesPlan, selected: pd.DataFrame, sim: Path, out: Path) -> dict:
    frames = {}
    for c in plan.conditions:
        trials = pd.concat([read_results(sim / slug(c) / o) for o in plan.objects if (sim / slug(c) / o).exists()],
                           ignore_index=True)
        grips = selected[selected["condition"] == c][["grasp_id", *FEATURES]]
        t = ordinal_from_trials(trials, grips, features=list(FEATURES), source=f"sim/{slug(c)}")
        frame = t.to_frame()
        atomic_write(out / f"experience_{slug(c)}.csv", lambda p, f=frame: f.to_csv(p, index=False))
        frames[c] = frame
    return frames


def _read_tables(plan: MoralesPlan, out: Path) -> dict:
    return {c: pd.read_csv(out / f"experience_{slug(c)}.csv", dtype={"execution_id": str, "configuration": str})
            for c in plan.conditions}


def _analysis(plan: MoralesPlan, frames: dict, progress) -> dict:
    out = {"table1": {}, "table2": {}, "fig6": {}, "fig7": {}}
    for c in plan.conditions:
        t = ordinal_from_frame(frames[c], group="configuration", classes=CLASSES, features=list(FEATURES))
        counts = dict(zip(CLASSES, t.class_counts.tolist()))
        out["table1"][c] = {"counts": counts, "total": t.n_rows, "configurations": t.n_groups}
        if t.n_groups < 2:
            out["table2"][c] = out["fig6"][c] = None
            continue
        out["table2"][c] = {m: r.to_dict() for m, r in table2(t, OrdinalSettings(seed=plan.seed),
                                                              progress=progress).items()}
        sizes = sorted({int(round(s)) for s in np.geomspace(10, max(11, int(0.6 * t.n_rows)), 7)})
        knn = TunedVotingKNN(random_state=plan.seed)
        out["fig6"][c] = ordinal_learning_curve(knn, t.X, t.y, t.groups, len(CLASSES), sizes,
                                                repeats=plan.curve_repeats, seed=plan.seed).to_dict()
        out["fig6"][c]["random_closed_form"] = random_baseline(t.class_counts).mean
    t = ordinal_from_frame(frames["light/high"], group="configuration", classes=CLASSES, features=list(FEATURES))
    base = ExplorationSettings(repeats=plan.explore_repeats, candidates=plan.candidates, seed=plan.seed)
    try:
        knn_rules = exploration_study(t.X, t.y, t.groups, len(CLASSES), ("min_confidence", "random"), base,
                                      progress=progress)
        gp = exploration_study(t.X, t.y, t.groups, len(CLASSES), ("gp_variance", "gp_entropy"),
                               replace(base, repeats=plan.gp_repeats, steps=plan.gp_steps), progress=progress)
        out["fig7"] = {"condition": "light/high", "knn": knn_rules.to_dict(), "gp": gp.to_dict(),
                       "settings": base.to_dict()}
    except Exception as exc:  # noqa: BLE001 (a pool too small for the study is reported, not fatal)
        out["fig7"] = {"condition": "light/high", "error": str(exc)}
    return out


def reproduce_morales(out_dir: str | Path, *, objects: tuple, quick: bool = False, seed: int = 0, workers: int = 2,
                      per_object: int | None = None, resume: bool = False, progress: Progress | None = None) -> dict:
    """Run (or continue) the study in ``out_dir``; returns summary.json's content.

    Args:
        out_dir: the study's folder. objects: four built-in planar objects.
        quick: the QUICK sizes (3 configurations per object, fewer repeats).
        seed: seed of the camera noise, the selection, the trials and the splits.
        workers: processes for the trials. per_object: configurations kept per object.
        resume: skip finished stages; the trials resume shard by shard.
    """
    t_start = time.perf_counter()
    plan = plan_morales(tuple(objects), quick=quick, seed=seed, workers=workers, per_object=per_object)
    out = Path(out_dir)
    runner = StageRunner(out, resume=resume, progress=progress)
    settings_path = out / "settings.json"
    settings = {**plan.to_dict(), "scene": SceneParams().to_dict()}  # another contact model is another run
    if resume and settings_path.exists() and json.loads(settings_path.read_text()) != settings:
        raise GraspLabError(f"{str(out)!r} holds a run with other settings; use a new folder or the same options")
    write_json(settings_path, settings)
    csv_load = lambda p: pd.read_csv(p, dtype={"grasp_id": str, "grip_id": str})  # noqa: E731
    csv_write = lambda df, p: df.to_csv(p, index=False)  # noqa: E731
    configs = runner.run("synthesize", lambda: _synthesize(plan), cache="configurations.csv", load=csv_load,
                         write=csv_write)
    selected = runner.run("select", lambda: _select(plan, configs), cache="selected.csv", load=csv_load,
                          write=csv_write)
    sim = out / "sim"
    runner.run("simulate", lambda: _simulate(plan, selected, sim, resume, progress), cache="sim/done.json",
               load=lambda p: json.loads(p.read_text()))
    frames = runner.run("tables", lambda: _tables(plan, selected, sim, out),
                        cache=f"experience_{slug(plan.conditions[-1])}.csv", load=lambda p: _read_tables(plan, out))
    analysis = runner.run("analysis", lambda: _analysis(plan, frames, progress), cache="analysis.json",
                          load=lambda p: json.loads(p.read_text()),
                          write=lambda v, p: p.write_text(json.dumps(v, indent=2)))
    summary = runner.run("report", lambda: write_morales_report(out, plan, analysis, configs, selected, runner.timings,
                                                                time.perf_counter() - t_start))
    return summary
