"""A synthetic grasp-experience table: a documented stand-in for data, not a model of physics.

Until grasplab's simulator produces experience, ``make demo`` and the tests need a table that
looks like goins-2016's (522 grasps of nine objects, twelve metrics, ten shake trials each)
and has the structure the methods are meant to find: correlated metrics, a few of them
informative, a non-linear success surface. ``make_synthetic_experience`` draws one.

The generative model is spelled out in docs/data-format.md ("The synthetic generator") and
the constants below are the whole of it; nothing in it was fitted to real grasps.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from grasplab.errors import DataError
from grasplab.metrics.names import METRIC_NAMES
from grasplab.util import check_count

#: Grasps per object in goins-2016 Fig. 2 (522 in all), in the paper's order.
PAPER_COUNTS: dict[str, int] = {
    "pitcher": 56, "water_bottle": 59, "cracker_box": 57, "soap_dispenser": 59, "martini_glass": 61,
    "wire_spool": 57, "remote": 54, "soda_can": 55, "cd_case": 64,
}


#: Per-object constants: (logit offset of success, P(power grasp), log size of the object).
#: Invented, plausible orderings (a martini glass is harder to hold than a cracker box);
#: any other object name gets NEUTRAL_OBJECT.
OBJECT_PARAMS: dict[str, tuple[float, float, float]] = {
    "pitcher": (-0.2, 0.65, 0.6),
    "water_bottle": (0.1, 0.60, 0.1),
    "cracker_box": (0.3, 0.45, 0.4),
    "soap_dispenser": (0.0, 0.50, -0.1),
    "martini_glass": (-0.5, 0.35, 0.2),
    "wire_spool": (0.2, 0.55, 0.0),
    "remote": (-0.3, 0.30, -0.4),
    "soda_can": (0.3, 0.70, -0.2),
    "cd_case": (-0.4, 0.20, -0.6),
}
NEUTRAL_OBJECT: tuple[float, float, float] = (0.0, 0.5, 0.0)

#: Intercept of the success logit, set so that about 70 % of grasps are good at 0.8 with
#: ten trials (goins-2016 §4: 376 of 522, 72 %).
INTERCEPT = 3.8


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-x))


def _check_counts(n_per_object: Mapping[str, int] | None, trials: int) -> dict[str, int]:
    counts = dict(PAPER_COUNTS if n_per_object is None else n_per_object)
    bad = {k: v for k, v in counts.items()
           if not isinstance(k, str) or isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0}
    if bad:
        raise DataError(f"n_per_object: expected object name -> count >= 0, got {bad}")
    if sum(counts.values()) == 0:
        raise DataError("n_per_object: at least one grasp is needed (all counts are 0)")
    check_count(trials, "trials (shake trials per grasp)", 1, error=DataError)
    return counts


def _latents(rng: np.random.Generator, p_power: np.ndarray) -> dict[str, np.ndarray]:
    """The grasp factors every metric and the success probability derive from.

    power: (n,) bool grasp type. enclosure: how deeply the hand wraps the object (power grasps
    wrap more). centring: contacts close to the centre of mass. alignment: hand axis relative
    to the object axis. closure: over- (+) or under- (-) closure of the fingers. wrench:
    spread of contact normals, which drives the wrench metrics.
    """
    n = p_power.shape[0]
    power = rng.random(n) < p_power
    z = rng.standard_normal((n, 5))
    tau = np.where(power, 1.0, -1.0)
    return {"power": power, "enclosure": 0.5 * tau + 0.85 * z[:, 0], "centring": z[:, 1],
            "alignment": z[:, 2], "closure": z[:, 3], "wrench": z[:, 4], "tau": tau}


def _success_logit(lat: Mapping[str, np.ndarray], offset: np.ndarray) -> np.ndarray:
    """Smooth, non-linear: saturating in enclosure, an enclosure x centring interaction, and
    optima inside the range of alignment and closure (mid-range skewness and finger limit)."""
    a, b, c, d = lat["enclosure"], lat["centring"], lat["alignment"], lat["closure"]
    return (INTERCEPT + offset + 1.4 * np.tanh(a) + 1.0 * b + 0.4 * a * b
            - 0.6 * (c - 0.6) ** 2 - 0.8 * d ** 2 + 0.05 * lat["wrench"])


def _metrics(lat: Mapping[str, np.ndarray], size: np.ndarray, e: np.ndarray) -> dict[str, np.ndarray]:
    """The twelve Table 1 metrics, each inside its Table 1 range; ``e``: (n, 12) unit noise."""
    a, b, c, d, h, tau = (lat[k] for k in ("enclosure", "centring", "alignment", "closure", "wrench", "tau"))
    q = 0.8 * h + 0.6 * e[:, 9]  # force-closure margin: epsilon is 0 where it is negative
    m = {
        "equilateralness": _sigmoid(0.8 + 0.5 * b + 0.25 * h + 0.6 * e[:, 0]),
        "grasp_volume": 669.0 * _sigmoid(-1.6 + size + 0.1 * h + 0.6 * e[:, 1]),
        "finger_extension": _sigmoid(0.2 - 0.9 * a + 0.3 * d + 0.4 * e[:, 2]),
        "finger_spread": _sigmoid(-0.3 * tau + 0.35 * b + 0.3 * c + 0.7 * e[:, 3]),
        "finger_limit": _sigmoid(0.9 * d + 0.35 * a + 0.5 * e[:, 4]),
        "parallel_symmetry": 0.5 * _sigmoid(-0.6 - 0.6 * b + 0.45 * e[:, 5]),
        "perpendicular_symmetry": 0.5 + 0.5 * _sigmoid(-0.3 - 0.6 * b + 0.2 * c + 0.6 * e[:, 6]),
        "volume_enclosed": _sigmoid(-0.6 + 0.8 * a + 0.2 * b + 0.5 * e[:, 7]),
        "skewness": 180.0 * _sigmoid(-0.5 + 0.9 * c + 0.3 * e[:, 8]),
        "epsilon": np.clip(0.12 * (q + 0.5), 0.0, 1.0),
        "wrench_volume": 64.0 * _sigmoid(-3.0 + 0.9 * h + 0.6 * e[:, 10]),
        "grasp_energy": 0.8 - 1.0 * a - 0.6 * b + 0.5 * np.abs(d) + 0.35 * e[:, 11],
    }
    return {name: m[name] for name in METRIC_NAMES}


def make_synthetic_experience(n_per_object: Mapping[str, int] | None = None, *,
                              seed: int | np.random.Generator = 0, trials: int = 10) -> pd.DataFrame:
    """Draw a synthetic grasp-experience table (a stand-in for data; see docs/data-format.md).

    Args:
        n_per_object: grasps per object name; default ``PAPER_COUNTS`` (goins-2016 Fig. 2,
            522 grasps). Names outside ``OBJECT_PARAMS`` get neutral constants.
        seed: int seed, or a Generator (which is advanced). Same seed, same table.
        trials: shake trials per grasp (goins-2016: 10).

    Returns:
        DataFrame, one row per grasp, objects in the order given: ``grasp_id``
        (``<object>_<k>``, k = 001.. within the object), ``object``, ``grasp_type``
        ("power"/"precision"), the twelve ``METRIC_NAMES`` columns (Table 1 units),
        ``trial_1``..``trial_<trials>`` (int 0/1), ``successes``, ``trials`` (int),
        ``success_rate`` (float in [0, 1]).

    Raises:
        DataError: negative or non-integer counts, no grasps, or ``trials`` < 1.
    """
    counts = _check_counts(n_per_object, trials)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    objects = np.repeat(np.array(list(counts), dtype=object), list(counts.values()))
    params = np.array([OBJECT_PARAMS.get(o, NEUTRAL_OBJECT) for o in objects]).reshape(-1, 3)
    lat = _latents(rng, params[:, 1])
    noise = rng.standard_normal((objects.shape[0], len(METRIC_NAMES)))
    p_success = _sigmoid(_success_logit(lat, params[:, 0]))
    outcomes = (rng.random((objects.shape[0], trials)) < p_success[:, None]).astype(np.int64)

    ids = [f"{o}_{k:03d}" for o, n in counts.items() for k in range(1, n + 1)]
    frame: dict[str, object] = {"grasp_id": ids, "object": objects.astype(str).tolist(),
                                "grasp_type": np.where(lat["power"], "power", "precision").tolist()}
    frame.update(_metrics(lat, params[:, 2], noise))
    frame.update({f"trial_{t + 1}": outcomes[:, t] for t in range(trials)})
    successes = outcomes.sum(axis=1)
    frame.update({"successes": successes, "trials": np.full(objects.shape[0], trials, dtype=np.int64),
                  "success_rate": successes / trials})
    return pd.DataFrame(frame)
