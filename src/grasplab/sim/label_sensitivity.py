"""Which simulator settings the shake labels depend on: one setting changed at a time.

A fixed grasp set is run under the default settings and then under each step of
:data:`PARAMETER_STEPS` (friction, mass, contact softness, friction impedance, timestep, noise, shake magnitude),
with the same trial seeds; each step's success rate and share of good grasps is compared with
the default's. docs/sim-sensitivity.md has the study on the built-in objects.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.hands import Grasp, Hand
from grasplab.sim.protocols import GoinsProtocol, NoiseParams, ShakeProfile
from grasplab.sim.scene import Scene, SceneParams
from grasplab.sim.trial import run_trial, trial_seed

__all__ = ["PARAMETER_STEPS", "Step", "label_sensitivity"]


@dataclass(frozen=True)
class Step:
    """One changed setting: ``parameter`` set to ``value`` (``label`` says it in words)."""

    parameter: str
    value: float
    label: str


PARAMETER_STEPS: tuple[Step, ...] = (
    Step("friction", 0.5, "pad friction x0.5"), Step("friction", 1.5, "pad friction x1.5"),
    Step("mass", 0.5, "object mass x0.5"), Step("mass", 2.0, "object mass x2"),
    Step("contact_timeconst", 0.009, "contact time constant 9 ms (softer)"),
    Step("contact_timeconst", 0.012, "contact time constant 12 ms (softer)"),
    Step("impratio", 1.0, "impratio 1 (friction as soft as the normal)"), Step("impratio", 30.0, "impratio 30"),
    Step("timestep", 0.0015, "timestep 1.5 ms"), Step("timestep", 0.004, "timestep 4 ms (time constant 8 ms)"),
    Step("noise", 0.0, "no placement/friction/mass noise"), Step("noise", 2.0, "noise x2"),
    Step("shake", 0.5, "shake velocity and acceleration x0.5"), Step("shake", 1.5, "shake x1.5"),
)
"""The default steps: each a change of one setting from the Goins defaults."""


def _setup(step: Step | None, hand: Hand, obj: ObjectModel, base: GoinsProtocol):
    """(scene params, protocol, object) of one step (the defaults for None)."""
    params, proto, o = SceneParams(), base, obj
    if step is None:
        return params, proto, o
    v = step.value
    if step.parameter == "friction":
        proto = dataclasses.replace(base, friction=hand.pad_friction * v)
    elif step.parameter == "mass":
        o = dataclasses.replace(obj, mass=obj.mass * v, inertia=obj.inertia * v)
    elif step.parameter in ("contact_timeconst", "impratio"):  # a SceneParams field of that name
        params = SceneParams(**{step.parameter: v})
    elif step.parameter == "timestep":
        params = SceneParams(timestep=v, contact_timeconst=max(SceneParams().contact_timeconst, 2 * v))
    elif step.parameter == "noise":
        n = base.noise
        proto = dataclasses.replace(base, noise=NoiseParams(*(v * x for x in dataclasses.astuple(n))))
    elif step.parameter == "shake":
        s = base.shake
        proto = dataclasses.replace(base, shake=ShakeProfile(s.peak_velocity * v, s.peak_acceleration * v))
    else:
        raise SimError(f"unknown sensitivity parameter {step.parameter!r}; valid: "
                       f"{', '.join(sorted({s.parameter for s in PARAMETER_STEPS}))}")
    return params, proto, o


def _rates(hand, obj, grasps, step, base, trials, seed) -> tuple[np.ndarray, int, int]:
    """(per-grasp success rates over executed trials (NaN: none executed), executed trials,
    successes)."""
    params, proto, o = _setup(step, hand, obj, base)
    scene = Scene(hand, o, params)
    rates, executed, successes = np.full(len(grasps), np.nan), 0, 0
    for i, g in enumerate(grasps):
        rows = [run_trial(scene, g, proto, t, trial_seed(seed, g.id, t)) for t in range(trials)]
        ok = [r.outcome == "success" for r in rows if r.executed]
        executed += len(ok)
        successes += sum(ok)
        if ok:
            rates[i] = float(np.mean(ok))
    return rates, executed, successes


def label_sensitivity(hand: Hand, obj: ObjectModel, grasps: list[Grasp], *, trials: int, seed: int,
                      steps: tuple[Step, ...] = PARAMETER_STEPS, progress=None) -> pd.DataFrame:
    """The success rate and good share of ``grasps`` under the defaults and under each step.

    Args:
        hand, obj: what the grasps are for. grasps: the fixed set.
        trials: shake trials per grasp and setting (same seeds in every setting).
        seed: run seed of :func:`~grasplab.sim.trial.trial_seed`.
        steps: the changes to try, one at a time.
        progress: optional ``progress(stage, done, total)``.

    Returns:
        One row per setting (the defaults first): parameter, value, label, executed (trials),
        success_rate (over executed trials), good_share (grasps at >= the protocol's threshold,
        over grasps with an executed trial), delta_success and delta_good (minus the
        defaults'), labels_changed (grasps whose good/bad label differs from the defaults').

    Raises:
        SimError: no grasps, trials < 1, or an unknown parameter.
    """
    if not grasps:
        raise SimError("label_sensitivity: no grasps")
    if trials < 1:
        raise SimError(f"label_sensitivity: trials must be >= 1, got {trials}")
    base = GoinsProtocol()
    rows, good0, ok0 = [], None, None
    for k, step in enumerate((None, *steps)):
        rates, executed, successes = _rates(hand, obj, grasps, step, base, trials, seed)
        ok = ~np.isnan(rates)
        good = ok & (np.nan_to_num(rates) >= base.good_threshold)
        rate = successes / executed if executed else np.nan
        if step is None:
            good0, ok0 = good, ok
        both = ok & ok0
        rows.append({"parameter": "default" if step is None else step.parameter,
                     "value": np.nan if step is None else step.value,
                     "label": "Goins defaults" if step is None else step.label, "executed": int(executed),
                     "success_rate": rate, "good_share": float(good[ok].mean()) if ok.any() else np.nan,
                     "labels_changed": int((good[both] != good0[both]).sum())})
        if progress is not None:
            progress("sensitivity", k + 1, len(steps) + 1)
    out = pd.DataFrame(rows)
    out["delta_success"] = out["success_rate"] - out["success_rate"].iloc[0]
    out["delta_good"] = out["good_share"] - out["good_share"].iloc[0]
    return out
