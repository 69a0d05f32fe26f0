"""The CD case, a flat object lying on the table: its sourced size and mass, which BarrettHand
grasp can span it at all, and that the one that can (a two-finger pinch across its 125 mm side)
reaches, lifts and holds it, still and through the shake. docs/objects.md, "Flat objects", has the measurements."""

import numpy as np

from grasplab.geometry import builtin_object
from grasplab.grasps.sampler import sample_grasps_by_mode
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim import GoinsProtocol, Scene, SceneParams, run_trial

# F1 and F2 opposed at spread pi/2 along the hand's x, laid across the case's 125 mm side (the
# object's y); approach straight down; F3 folded; palm height where the walk-in of the sampler
# stops (fingertips 0.5 mm above the table); the quaternion turns the hand's x onto the object's y
CENTRED_PINCH = Grasp("pinch", "cd_case", [0.0, 0.0, 0.1567], [0.0, 0.70710678, 0.70710678, 0.0],
                      spread=np.pi / 2, preshape=[0.0, 0.0, 2.44])


def open_fingertips(spread: float):
    """Fingertip centres (F1, F2, F3) of the open hand in the hand frame [m] and the fingertip
    radius [m], from the hand's own MuJoCo model."""
    hand = barrett_hand()
    kin = hand.kinematics()
    kin.forward(hand.joint_values(spread))
    tips = np.array([kin.data.site(f"{f}_tip").xpos for f in ("f1", "f2", "f3")])
    return tips, float(kin.model.geom("f1_distal").size[0])


def test_the_cd_case_has_its_sourced_size_and_mass_and_lies_flat():
    obj = builtin_object("cd_case")
    v = np.asarray(obj.vertices)
    assert np.allclose(v.max(axis=0) - v.min(axis=0), [0.142, 0.125, 0.0104], atol=1e-9)
    assert abs(v[:, 2].min()) < 1e-12  # the large face rests on the table
    # case 68-100 g and a 15-20 g disc (docs/objects.md, "Flat objects")
    assert 0.083 <= obj.mass <= 0.120


def test_only_f1_and_f2_at_a_wide_spread_span_the_case():
    short_side, long_side = 0.125, 0.142
    tips, r = open_fingertips(np.pi / 2)
    gap_f1_f2 = np.linalg.norm(tips[0] - tips[1]) - 2 * r
    assert short_side < gap_f1_f2 < long_side, gap_f1_f2  # across the short side only, with 2.6 mm each side
    for spread in np.linspace(0.0, np.pi / 2, 7):
        tips, r = open_fingertips(spread)
        for k in (0, 1):
            assert np.linalg.norm(tips[2] - tips[k]) - 2 * r < short_side, spread  # F3 never reaches around


def test_the_centred_pinch_lifts_the_case_and_holds_it_still():
    scene = Scene(barrett_hand(), builtin_object("cd_case"))
    still = run_trial(scene, CENTRED_PINCH, GoinsProtocol(axes=(), settle_time=1.0), 0, 1)
    assert still.outcome == "success" and still.lifted and still.n_contacts >= 2, still
    assert still.displacement_m < 1e-3, still


def test_the_centred_pinch_holds_through_the_shake_under_the_default_contacts():
    """Elliptic cones at impratio 10 and a 6 ms time constant hold the pinch from the case's
    10.4 mm edges through the shake; the earlier pyramidal 4 ms / 8 ms model dropped it in every
    trial (docs/protocols.md, "Contact model")."""
    def held(params):
        scene = Scene(barrett_hand(), builtin_object("cd_case"), params)
        return sum(run_trial(scene, CENTRED_PINCH, GoinsProtocol(), s, s).outcome == "success" for s in range(5))

    assert held(SceneParams()) >= 4  # a good grasp: success rate >= 0.8
    assert held(SceneParams(cone="pyramidal", impratio=1.0, timestep=0.004, contact_timeconst=0.008)) == 0


def test_the_sampler_draws_the_centred_pinch_for_the_case():
    """The levelled approach of the sampler (docs/objects.md, "Flat objects") turns the case's
    table-stopped pinches of ``reproduce goins --quick`` (seed 8000) into ``CENTRED_PINCH``."""
    grasps, modes = sample_grasps_by_mode(builtin_object("cd_case"), barrett_hand(), 22, seed=8000)
    pinches = [g for g, m in zip(grasps, modes) if m == "pinch"]
    assert pinches
    for g in pinches:
        assert np.allclose(g.position, CENTRED_PINCH.position, atol=5e-4), g.position
        assert abs(float(np.dot(g.quaternion, CENTRED_PINCH.quaternion))) > 1 - 1e-9, g.quaternion
        assert g.spread == CENTRED_PINCH.spread and np.allclose(g.preshape, CENTRED_PINCH.preshape, atol=0.01)
