"""The BarrettHand's closing in the simulator, against the BH8's TorqueSwitch rules.

A 50 kg soda can is the fixed obstacle (it never moves under 15 N fingers). The closing
trajectory is read from a trial's recording: the ratchet lower limit of each closing joint is
its running maximum less ``ratchet_slack``, and the equality flags say when each clutch let go.
"""

import dataclasses

import numpy as np
import pytest

from grasplab.geometry import builtin_object
from grasplab.geometry.transforms import quat_from_axis_angle
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim import GoinsProtocol, Scene, run_trial

SIDE = quat_from_axis_angle([0, 1, 0], np.pi / 2)  # approach along +x
PROTOCOL = GoinsProtocol()
RATIO = barrett_hand().coupling
PROX, DIST = [0, 2, 4], [1, 3, 5]  # closing-joint columns: f1_prox, f1_dist, f2_prox, ...


@pytest.fixture(scope="module")
def fixed_can():
    base = builtin_object("soda_can")
    heavy = dataclasses.replace(base, mass=50.0, inertia=base.inertia * (50.0 / base.mass))
    return Scene(barrett_hand(), heavy)


def closing_trajectory(scene, x):
    """(q (chunks, 6) running maximum of each closing joint, engaged (chunks, 3), closing
    start chunk) of one trial with the palm at (x, 0, 0.06) approaching along +x."""
    rec = []
    run_trial(scene, Grasp("g", "soda_can", [x, 0.0, 0.06], SIDE), PROTOCOL, 0, 1, record=rec)
    q = np.array([r[1][:, 0] for r in rec[1:]]) + PROTOCOL.ratchet_slack
    engaged = np.array([r[3][scene.switch_eq] for r in rec[1:]]).astype(bool)
    start = int(np.flatnonzero((q > PROTOCOL.ratchet_slack + 1e-9).any(axis=1))[0])
    return q, engaged, start


def test_free_fingers_close_coupled_at_the_bh8_speed(fixed_can):
    # palm 0.3 m from the can: nothing is touched
    q, engaged, start = closing_trajectory(fixed_can, -0.33)
    assert engaged.all()
    dq = np.diff(q[start:], axis=0)  # from the first chunk above the ratchet's zero clamp
    assert np.allclose(dq[:, DIST], RATIO * dq[:, PROX], atol=2e-3)
    assert np.allclose(q[-1, PROX], 2.44, atol=0.01) and np.allclose(q[-1, DIST], 0.84, atol=0.01)
    # 2.44 rad at 2.44 rad/s: about 1 s from open to closed (chunks of control_steps steps)
    chunk = fixed_can.params.timestep * fixed_can.params.control_steps
    reached = np.flatnonzero((q[:, PROX] >= 2.43).all(axis=1))[0]
    assert 0.9 <= (reached - start + 1) * chunk <= 1.2


def test_distal_contact_stops_the_whole_finger(fixed_can):
    # palm 12 cm from the can: the fingertips meet it first
    q, engaged, _ = closing_trajectory(fixed_can, -0.12)
    assert engaged.all()  # no proximal link touched, so no clutch let go
    assert (q[-1, PROX] < 0.3).all()  # stopped far from the 2.44 rad limit
    assert np.allclose(q[-1, DIST], RATIO * q[-1, PROX], atol=5e-3)  # still coupled


def test_proximal_contact_releases_the_clutch_and_the_distal_closes_on(fixed_can):
    # power grasp: the proximal links meet the can
    q, engaged, start = closing_trajectory(fixed_can, -0.053)
    let_go = [int(np.argmax(~engaged[:, k])) for k in range(3) if (~engaged[:, k]).any()]
    assert len(let_go) == 3
    for k, t in enumerate(let_go):
        p, d = PROX[k], DIST[k]
        before = np.diff(q[start:t, [p, d]], axis=0)
        assert np.allclose(before[:, 1], RATIO * before[:, 0], atol=2e-3)  # coupled while free
        # the proximal link holds where the clutch let go; what it still turns (< one controller
        # update of travel at 2.44 rad/s) is its sinking into the soft contact under the
        # preload, about 1 mm at the link
        assert q[-1, p] - q[t, p] < 2.44 * fixed_can.params.timestep * fixed_can.params.control_steps
        assert q[-1, d] - q[t, d] > 0.3  # the distal link closes on, to its limit here
        assert q[-1, d] == pytest.approx(0.84, abs=0.02)
