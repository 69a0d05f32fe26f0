import numpy as np
import pytest

from grasplab.errors import SimError
from grasplab.geometry import builtin_object
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim import GoinsProtocol, Scene, run_trial, trial_seed
from grasplab.sim.label_sensitivity import Step, label_sensitivity

PINCH = Grasp("pinch", "remote_control", [0.0, 0.0, 0.1565], [0.0, 0.0, 1.0, 0.0], spread=0.0)
MISS = Grasp("miss", "remote_control", [0.0, 0.0, 0.30], [0.0, 0.0, 1.0, 0.0], spread=0.0)  # closes on air


def test_one_at_a_time_rows_against_direct_trials():
    hand, obj = barrett_hand(), builtin_object("remote_control")
    steps = (Step("friction", 0.02, "slippery"), Step("noise", 0.0, "no noise"))
    table = label_sensitivity(hand, obj, [PINCH, MISS], trials=1, seed=3, steps=steps)
    assert list(table["parameter"]) == ["default", "friction", "noise"]
    direct = [run_trial(Scene(hand, obj), g, GoinsProtocol(), 0, trial_seed(3, g.id, 0)).outcome for g in (PINCH, MISS)]
    assert table["success_rate"].iloc[0] == direct.count("success") / 2
    assert table["delta_success"].iloc[0] == 0 and table["labels_changed"].iloc[0] == 0
    slippery = table.iloc[1]
    assert slippery["success_rate"] < table["success_rate"].iloc[0]  # mu 0.02: under 1 N of friction from ~48 N of squeeze, against 1.3 N of weight
    assert np.isclose(slippery["delta_good"], slippery["good_share"] - table["good_share"].iloc[0])
    assert slippery["labels_changed"] == 1


def test_unknown_parameter_is_named():
    with pytest.raises(SimError, match="unknown sensitivity parameter 'gravity'"):
        label_sensitivity(barrett_hand(), builtin_object("remote_control"), [PINCH], trials=1, seed=0,
                          steps=(Step("gravity", 0.0, "none"),))


def test_each_scene_step_changes_its_one_setting():
    """The contact, friction-impedance and timestep steps change only their own SceneParams field
    (the timestep step also the time constant, where MuJoCo's 2 x timestep rule needs it)."""
    from dataclasses import asdict

    from grasplab.sim import SceneParams
    from grasplab.sim.label_sensitivity import PARAMETER_STEPS, _setup

    default = asdict(SceneParams())
    hand, obj = barrett_hand(), builtin_object("remote_control")
    for step in PARAMETER_STEPS:
        if step.parameter not in ("contact_timeconst", "impratio", "timestep"):
            continue
        params = asdict(_setup(step, hand, obj, GoinsProtocol())[0])
        changed = {k for k in default if params[k] != default[k]}
        assert params[step.parameter] == step.value, step
        assert changed <= {step.parameter, "contact_timeconst"}, (step, changed)
        assert params["contact_timeconst"] >= 2 * params["timestep"]
