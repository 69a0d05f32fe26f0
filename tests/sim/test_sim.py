import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd
import pytest

from grasplab.errors import SimError
from grasplab.geometry import builtin_object
from grasplab.geometry.transforms import quat_from_axis_angle, quat_mul
from grasplab.hands import Grasp, barrett_hand, parallel_jaw
from grasplab.sim import (GoinsProtocol, MoralesProtocol, Scene, SceneParams, ShakeProfile, get_protocol,
                          read_results, render_grasp, replay, run_trial, scene_xml, simulate, summarize, trial_seed)

SIDE = quat_from_axis_angle([0, 1, 0], np.pi / 2)  # approach along +x
DOWN = quat_from_axis_angle([1, 0, 0], np.pi)  # approach along -z


def can_power(gid="can"):
    return Grasp(gid, "soda_can", [-0.053, 0.0, 0.06], SIDE, spread=0.0)


@pytest.fixture(scope="module")
def can_scene():
    return Scene(barrett_hand(), builtin_object("soda_can"))


def run(scene, grasp, protocol, n):
    return [run_trial(scene, grasp, protocol, t, trial_seed(0, grasp.id, t)) for t in range(n)]


def test_power_grasp_around_soda_can_holds(can_scene):
    rows = run(can_scene, can_power(), GoinsProtocol(), 10)
    outcomes = [r.outcome for r in rows]
    assert outcomes.count("success") >= 9, outcomes
    held = [r for r in rows if r.outcome == "success"]
    assert all(r.n_contacts >= 3 and r.displacement_m < 0.03 for r in held)


def test_low_friction_pinch_on_heavy_pitcher_fails():
    # A friction-only pinch: flat parallel-jaw pads squeeze the vertical grip bar of the pitcher's
    # handle from outside (no caging). A 1 kg pitcher (about 0.7 l of water) hangs 0.1 m beside
    # the bar, so the pads must resist its weight (9.8 N) and its moment about the pad axis
    # (~1 N m); both capacities scale with friction. At mu = 0.1 (at most 2 x 0.1 x 70 N = 14 N,
    # and a tenth of the torsional grip) it turns and slips out while being lifted, in every
    # trial; with rubber pads (mu = 1) the same grasp lifts it, so friction is what decides.
    # (At 2 kg it is not friction: the grasp pivots out at any friction.) The light, empty
    # pitcher with rubber pads holds through the shake.
    q = quat_mul(quat_from_axis_angle([1, 0, 0], -np.pi / 2), quat_from_axis_angle([0, 1, 0], -np.pi / 2))
    g = Grasp("pinch", "pitcher", [0.1045 + 0.005, 0.0, 0.14], q)  # 5 mm off the grip's outer face
    base = builtin_object("pitcher")
    heavy = Scene(parallel_jaw(), dataclasses.replace(base, mass=1.0, inertia=base.inertia * (1.0 / base.mass)))
    slippery = run(heavy, g, GoinsProtocol(friction=0.1), 2)
    assert [(r.outcome, r.lifted) for r in slippery] == [("failure", False)] * 2, slippery
    rubber = run(heavy, g, GoinsProtocol(friction=1.0), 2)
    assert all(r.lifted for r in rubber), rubber
    light = run(Scene(parallel_jaw(), base), g, GoinsProtocol(), 1)[0]
    assert light.outcome == "success", light


def test_gravity_off_closed_grasps_hold():
    p = GoinsProtocol(gravity=(0.0, 0.0, 0.0))
    box = Scene(barrett_hand(), builtin_object("cracker_box"))
    g_box = Grasp("box", "cracker_box", [0.0, 0.0, 0.21 + 0.021], DOWN, spread=0.0)
    for sc, g in ((box, g_box), (Scene(barrett_hand(), builtin_object("soda_can")), can_power())):
        rows = run(sc, g, p, 2)
        assert all(r.n_contacts > 0 for r in rows)
        assert [r.outcome for r in rows] == ["success", "success"], (g.id, rows)


def test_parallel_jaw_holds_box_across_narrow_side():
    sc = Scene(parallel_jaw(), builtin_object("cracker_box"))
    q = quat_mul(quat_from_axis_angle([0, 0, 1], np.pi / 2), DOWN)  # jaws close along world y (60 mm)
    g = Grasp("pj", "cracker_box", [0.0, 0.0, 0.21 + 0.003], q)
    rows = run(sc, g, GoinsProtocol(), 3)
    assert [r.outcome for r in rows] == ["success"] * 3, rows


def test_grasp_inside_object_is_infeasible(can_scene):
    g = Grasp("inside", "soda_can", [0.0, 0.0, 0.06], SIDE)
    rows = run(can_scene, g, GoinsProtocol(), 2)
    assert [r.outcome for r in rows] == ["infeasible"] * 2
    assert "penetrates" in rows[0].warnings
    below = Grasp("below", "soda_can", [0.0, 0.0, -0.05], quat_from_axis_angle([1, 0, 0], 0.0))
    assert run(can_scene, below, GoinsProtocol(), 1)[0].outcome == "infeasible"


def test_instability_is_sim_error_not_failure(can_scene):
    rows = run(can_scene, can_power(), GoinsProtocol(speed_limit=1e-6), 1)
    assert rows[0].outcome == "sim_error" and rows[0].class_ is None


def test_contact_sensors_equal_contact_scan(can_scene):
    # the health check reads the penetration, and rows the hand-object contact count, from
    # sensors: they must equal min(contact.dist) and the count of hand-object contact pairs
    rec = []
    run_trial(can_scene, can_power(), GoinsProtocol(), 0, 1, record=rec)
    sc, m, d = can_scene, can_scene.model, can_scene.data
    sc.restore(rec[0])
    touching = 0
    for ctrl, ranges, table, eq_active in rec[1:]:
        d.ctrl[:] = ctrl
        d.eq_active[:] = eq_active
        m.jnt_range[sc.close_jnt] = ranges
        m.geom_contype[sc.table_geom] = m.geom_conaffinity[sc.table_geom] = table
        mujoco.mj_step(m, d, nstep=sc.params.control_steps)
        found, dist = d.sensordata[sc.sensor_deep:sc.sensor_deep + 2]
        assert (found > 0) == (d.ncon > 0)
        assert d.sensordata[sc.sensor_ho] == sc.contacts()[0]  # the row's n_contacts come from it
        if d.ncon:
            touching += 1
            assert dist == d.contact.dist[:d.ncon].min()
    assert touching > 100


def test_islands_setting_and_replay_identity(can_scene):
    assert can_scene.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ISLAND
    isl = Scene(barrett_hand(), builtin_object("soda_can"), SceneParams(islands=True))
    assert not isl.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ISLAND
    rec = []
    row = run_trial(isl, can_power(), GoinsProtocol(), 0, 3, record=rec)
    end = isl.data.qpos.copy()
    assert replay(isl, rec) == row.steps and np.array_equal(isl.data.qpos, end)


def test_morales_classes(can_scene):
    p = MoralesProtocol(trials=3, orientations=(0.0,))
    rows = run(can_scene, can_power(), p, 1)
    assert rows[0].class_ == "A" and rows[0].outcome == "success"
    far = Grasp("far", "soda_can", [-0.2, 0.0, 0.06], SIDE)  # closes on air: never lifted
    assert run(can_scene, far, p, 1)[0].class_ == "E"
    assert MoralesProtocol().orientation(11) == pytest.approx(4 * np.pi / 3)
    assert MoralesProtocol().trials == 12


def test_shake_profile_matches_table2_mapping():
    s = GoinsProtocol().shake
    assert s.period == pytest.approx(2 * np.pi * 4.67 / 40.76)
    t = np.linspace(0, s.period, 2001)
    ang = np.array([s.at(x)[0] for x in t])
    vel = np.gradient(ang, t)
    acc = np.gradient(vel, t)
    assert vel.max() == pytest.approx(4.67, rel=1e-3)
    assert acc.max() == pytest.approx(40.76, rel=1e-2)
    with pytest.raises(SimError, match="goins"):
        get_protocol("shakeit")


def test_same_seed_same_row_and_seeds_independent(can_scene):
    a = run_trial(can_scene, can_power(), GoinsProtocol(), 0, 123)
    run_trial(can_scene, can_power(), GoinsProtocol(), 1, 7)
    b = run_trial(can_scene, can_power(), GoinsProtocol(), 0, 123)
    assert a.same_as(b)
    assert trial_seed(0, "g", 0) != trial_seed(0, "g", 1) != trial_seed(1, "g", 0)


def _grasps():
    return [Grasp(f"g{i}", "soda_can", [-0.053 - 0.01 * i, 0.0, 0.06], SIDE) for i in range(3)]


def test_resume_after_interrupt_and_process_independence(tmp_path):
    hand, obj = barrett_hand(), builtin_object("soda_can")
    full = simulate(_grasps(), hand, obj, tmp_path / "one", trials=2, workers=1, batch_size=2, seed=5)
    assert full.trials == 6

    class Kill(Exception):
        pass

    def die(stage, done, total):
        if done >= 2:
            raise Kill

    with pytest.raises(Kill):
        simulate(_grasps(), hand, obj, tmp_path / "cut", trials=2, workers=1, batch_size=2, seed=5, progress=die)
    assert len(read_results(tmp_path / "cut")) == 2  # the finished batch survived
    with pytest.raises(SimError, match="resume"):
        simulate(_grasps(), hand, obj, tmp_path / "cut", trials=2, workers=1, seed=5)
    with pytest.raises(SimError, match="different run"):
        simulate(_grasps(), hand, obj, tmp_path / "cut", trials=2, workers=1, seed=6, resume=True)
    res = simulate(_grasps(), hand, obj, tmp_path / "cut", trials=2, workers=2, batch_size=2, seed=5, resume=True)
    assert res.new_trials == 4 and res.trials == 6
    a, b = read_results(tmp_path / "one"), read_results(tmp_path / "cut")
    assert not b.duplicated(["grasp_id", "trial"]).any()
    pd.testing.assert_frame_equal(a, b)
    # the summary kept while batches finish equals the one read back from the shards
    assert summarize(tmp_path / "cut", GoinsProtocol(), new_trials=res.new_trials, seconds=res.seconds) == res


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray instance started here (2 CPUs, no dashboard), shut down after the module; "local":
    never the cluster another test process may be running on this machine at the same time."""
    ray = pytest.importorskip("ray", reason="ray is not installed (pip install ray): Ray backend not tested")
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False,
             object_store_memory=100 * 1024**2)  # small: CI containers have little /dev/shm
    yield ray
    ray.shutdown()


@pytest.mark.slow
def test_ray_backend(tmp_path, local_ray):
    assert local_ray.is_initialized()
    hand, obj = barrett_hand(), builtin_object("soda_can")
    a = simulate(_grasps(), hand, obj, tmp_path / "local", trials=2, workers=1, seed=1, batch_size=2)
    b = simulate(_grasps(), hand, obj, tmp_path / "ray", trials=2, workers=2, seed=1, batch_size=2, backend="ray")
    assert a.trials == b.trials == 6
    assert len(list((tmp_path / "ray").glob("shard-*.parquet"))) == 3  # one shard per Ray task
    assert local_ray.is_initialized()  # the backend used the running instance and left it running
    pd.testing.assert_frame_equal(read_results(tmp_path / "local"), read_results(tmp_path / "ray"))


def test_scene_xml_and_render(tmp_path):
    hand, obj = barrett_hand(), builtin_object("soda_can")
    g = Grasp("g", "soda_can", [-0.053, 0.0, 0.06], SIDE, preshape=(0.3, 0.3, 0.3))
    m = mujoco.MjModel.from_xml_string(scene_xml(hand, obj, g))
    assert m.nkey == 1
    try:
        path = render_grasp(hand, obj, g, tmp_path / "g.png", width=160, height=120)
    except SimError as exc:
        assert "OpenGL" in str(exc)
        pytest.skip(f"no GL here: {exc}")
    assert path.stat().st_size > 1000


def test_scene_xml_takes_closed_joint_values():
    hand, obj = barrett_hand(), builtin_object("soda_can")
    g = Grasp("g", "soda_can", [-0.053, 0.0, 0.06], SIDE, preshape=(0.3, 0.3, 0.3))
    m = mujoco.MjModel.from_xml_string(scene_xml(hand, obj, g, joint_values={"f1_prox": 1.2, "f1_dist": 0.7}))
    key = m.key_qpos[0]
    assert key[m.jnt_qposadr[m.joint("hand/f1_prox").id]] == pytest.approx(1.2)
    assert key[m.jnt_qposadr[m.joint("hand/f1_dist").id]] == pytest.approx(0.7)
    assert key[m.jnt_qposadr[m.joint("hand/f2_prox").id]] == pytest.approx(0.3)  # the preshape elsewhere
    with pytest.raises(SimError, match="no joints"):
        scene_xml(hand, obj, g, joint_values={"thumb": 0.1})


MESHES = Path(__file__).resolve().parents[2] / ".." / "shared" / "meshes"


@pytest.mark.skipif(not (MESHES / "WineGlass.STL").exists(), reason="../shared/meshes is absent")
def test_real_cad_mesh_simulates():
    from grasplab.geometry import load_object

    glass = load_object(MESHES / "WineGlass.STL", units="mm", mass=0.17, up="+y", decomposition="hull")
    sc = Scene(barrett_hand(), glass)
    # far above the glass: closes on air, never lifted, but the scene runs cleanly
    g = Grasp("air", glass.name, [0.06, 0.4, 0.06], quat_from_axis_angle([1, 0, 0], np.pi / 2))
    r = run(sc, g, GoinsProtocol(), 1)[0]
    assert r.outcome in ("failure", "success")
