"""Trials without a pre-grasp (``pregrasp_distance=None``) reproduce, bit for bit, what the
revision before the pre-grasp existed recorded: every field of each trial's row and the scene's
final joint positions. So adding the pre-grasp phase changed nothing for a protocol that leaves
it out. The fixture was recorded under the contact model of its revision (pyramidal cones, a
4 ms step, an 8 ms contact time constant), so the cases run under those settings
(``FIXTURE_SCENE``), given explicitly.

The cases cover held side grasps, a grasp from above, a Morales trial (its return to place), a
failing pinch and two grasps that hold in some trials only, with the protocols' placement noise. The fixture
(fixtures/trials_without_pregrasp.json) is written by the revision it names (``revision``) and
kept; rewrite it only for a change meant to change trial outcomes, with this file as a script
run against that revision's ``src``:

    PYTHONPATH=<checkout>/src .venv/bin/python tests/sim/test_trial_regression.py REVISION \
        tests/sim/fixtures/trials_without_pregrasp.json
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from grasplab.geometry import builtin_object
from grasplab.geometry.transforms import quat_from_axis_angle
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim import Scene, SceneParams, get_protocol, run_trial, trial_seed

FIXTURE_PATH = Path(__file__).parent / "fixtures" / "trials_without_pregrasp.json"
SIDE = quat_from_axis_angle([0, 1, 0], np.pi / 2)  # approach along +x
DOWN = quat_from_axis_angle([1, 0, 0], np.pi)  # approach along -z
FIXTURE_SCENE = SceneParams(timestep=0.004, contact_timeconst=0.008, cone="pyramidal", impratio=1.0)

# (protocol, object, grasp id, palm position in the object frame [m], orientation, spread [rad],
# preshape, trials); the last three grasps are the sampler's soda_can-0, -3 and -5 (seed 123)
# rounded: a pinch from above that fails, and two grasps that hold in some trials only
CASES = [
    ("goins", "soda_can", "power", [-0.053, 0.0, 0.06], SIDE, 0.0, None, 3),
    ("goins", "soda_can", "high_side", [-0.055, 0.0, 0.086], SIDE, 0.0, None, 2),
    ("goins", "cracker_box", "top", [0.0, 0.0, 0.231], DOWN, 0.0, None, 2),
    ("morales", "soda_can", "power", [-0.053, 0.0, 0.06], SIDE, 0.0, None, 1),
    ("goins", "soda_can", "pinch", [-0.0076, 0.0029, 0.1692], [0.0531, -0.655, -0.7501, 0.0736], 1.5708,
     (0.0, 0.0, 2.44), 2),
    ("goins", "soda_can", "tilted", [0.044, -0.005, 0.1236], [0.4479, -0.2281, -0.864, 0.0294], 0.4389, None, 4),
    ("goins", "soda_can", "low_side", [-0.0608, -0.0226, 0.1045], [0.2184, -0.7744, 0.0244, -0.5933], 0.6756,
     None, 4),
]


def run_cases() -> dict:
    """Per case, the trials' rows and final joint positions, keyed ``protocol/object/grasp/trial``."""
    hand, out = barrett_hand(), {}
    for protocol, name, gid, pos, quat, spread, preshape, trials in CASES:
        scene = Scene(hand, builtin_object(name), FIXTURE_SCENE)
        quat = np.asarray(quat, dtype=float) / np.linalg.norm(quat)  # the rounded ones, exactly unit
        grasp = Grasp(gid, name, pos, quat, spread=spread, preshape=preshape)
        for t in range(trials):
            row = run_trial(scene, grasp, get_protocol(protocol), t, trial_seed(0, gid, t)).to_dict()
            out[f"{protocol}/{name}/{gid}/{t}"] = {"row": {k: _plain(v) for k, v in row.items()},
                                                  "qpos_end": scene.data.qpos.tolist()}
    return out


def _plain(v):
    return v.item() if isinstance(v, np.generic) else v


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


@pytest.fixture(scope="module")
def now():
    return run_cases()


@pytest.fixture(scope="module")
def stored():
    return json.loads(FIXTURE_PATH.read_text())


def test_the_cases_are_the_fixtures_and_they_vary(now, stored):
    assert set(now) == set(stored["trials"])
    outcomes = {v["row"]["outcome"] for v in stored["trials"].values()}
    assert {"success", "failure"} <= outcomes  # both labels are covered


@pytest.mark.parametrize("key", [f"{c[0]}/{c[1]}/{c[2]}/{t}" for c in CASES for t in range(c[-1])])
def test_trials_without_pregrasp_match_the_revision_before_it(now, stored, key):
    got, want = now[key], stored["trials"][key]
    diff = [k for k in want["row"] if not _same(got["row"][k], want["row"][k])]
    assert not diff, {k: (got["row"][k], want["row"][k]) for k in diff}
    assert got["qpos_end"] == want["qpos_end"]  # exact: the same physics, step for step


if __name__ == "__main__":
    revision, path = sys.argv[1], Path(sys.argv[2])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"revision": revision, "trials": run_cases()}, indent=1) + "\n")
    print(f"wrote {path}")
