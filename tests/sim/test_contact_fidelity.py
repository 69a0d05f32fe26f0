"""Fingertip grasps in the simulator: no friction creep, no set-point staircase.

The grasp: the BarrettHand from straight above a TV remote lying on the table, fingertips on
the table beside its 22 mm sides (F1 and F2 on one side, F3 on the other): 12 + 12 + 24 N of
normal force at pad friction 0.9 hold its 1.3 N weight 30 times over, so by Coulomb's law it
cannot slide. See docs/protocols.md, "Friction creep and the set-point staircase" and "Contact
model": the two defects were found under pyramidal cones at impratio 1 (``PYRAMIDAL``, the
contact model before the present one), where the no-slip solver is the only cure for creep;
elliptic cones at impratio 10 (the default) also stop it.
"""

import numpy as np

from grasplab.geometry import builtin_object
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim import GoinsProtocol, Scene, SceneParams, run_trial, trial_seed
from grasplab.sim.trial import interpolated_setpoints

PINCH = Grasp("pinch", "remote_control", [0.0, 0.0, 0.1565], [0.0, 0.0, 1.0, 0.0], spread=0.0)
HOLD = GoinsProtocol(axes=(), settle_time=2.0)  # lift, then hold still for 2 s
PYRAMIDAL = dict(cone="pyramidal", impratio=1.0, timestep=0.004, contact_timeconst=0.008)


def scene(**params):
    return Scene(barrett_hand(), builtin_object("remote_control"), SceneParams(**params))


def test_a_held_fingertip_grasp_does_not_creep():
    still = run_trial(scene(), PINCH, HOLD, 0, 1)
    assert still.outcome == "success" and still.displacement_m < 1e-3, still
    # MuJoCo's soft friction alone lets the remote slide out of the fingertips
    creeping = run_trial(scene(**PYRAMIDAL, noslip_iterations=0), PINCH, HOLD, 0, 1)
    assert creeping.displacement_m > 3e-3, creeping
    assert run_trial(scene(**PYRAMIDAL), PINCH, HOLD, 0, 1).displacement_m < 1e-3  # the no-slip solver cures it
    assert run_trial(scene(noslip_iterations=0), PINCH, HOLD, 0, 1).displacement_m < 1e-3  # so does impratio 10


def test_under_pyramidal_cones_the_fingertip_grasp_survives_the_shake_only_with_both_fixes():
    def outcomes(**params):
        sc = scene(**{**PYRAMIDAL, **params})
        return [run_trial(sc, PINCH, GoinsProtocol(), t, trial_seed(0, PINCH.id, t)).outcome for t in range(2)]

    assert outcomes() == ["success"] * 2
    assert outcomes(interpolate_setpoints=False) == ["failure"] * 2
    assert outcomes(noslip_iterations=0) == ["failure"] * 2


def test_interpolated_setpoints_are_linear_and_end_on_each_row():
    rows = np.array([[1.0, 2.0, 0, 0, 0, 0], [3.0, 2.0, 0, 0, 0, 1.0]])
    sub = interpolated_setpoints(np.zeros(6), rows, 4)
    assert sub.shape == (2, 4, 6)
    assert np.array_equal(sub[:, -1], rows)
    assert np.allclose(sub[0, :, 0], [0.25, 0.5, 0.75, 1.0])
    assert np.allclose(sub[1, :, 0], [1.5, 2.0, 2.5, 3.0]) and np.allclose(sub[1, :, 1], 2.0)
