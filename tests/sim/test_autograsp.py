"""Kinematic closing (autograsp) on the BarrettHand: contacts, no contact, infeasible, invariance."""

import numpy as np
import pytest

from grasplab.geometry import ObjectModel, builtin_object
from grasplab.geometry.transforms import mat_to_quat, quat_from_axis_angle, quat_mul, quat_rotate
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim.autograsp import AutograspParams, AutoGrasper

SIDE = quat_from_axis_angle([0, 1, 0], np.pi / 2)  # approach along +x


@pytest.fixture(scope="module")
def can_grasper():
    return AutoGrasper(barrett_hand(), builtin_object("soda_can"), batch=4)


def test_power_grasp_on_the_can_touches_with_all_three_fingers(can_grasper):
    r = can_grasper.close_grasp(Grasp("power", "soda_can", [-0.053, 0.0, 0.06], SIDE), samples=True)
    assert r.feasible and r.converged and r.reason == ""
    assert r.fingers_in_contact.tolist() == [0, 1, 2]
    assert np.all(np.abs(r.distances) <= 1e-4)
    # contact points on the can's side (radius 33 mm), normals into it
    radial = np.linalg.norm(r.points[:, :2], axis=1)
    assert np.allclose(radial, 0.033, atol=2e-4)
    inward = -r.points[:, :2] / radial[:, None]
    assert np.all(np.einsum("ij,ij->i", r.normals[:, :2], inward) > 0.9)
    assert r.stalled.any()
    assert r.sample_points is not None and r.sample_points.shape == r.sample_normals.shape


def test_grasp_away_from_the_object_closes_fully_without_contact(can_grasper):
    r = can_grasper.close_grasp(Grasp("far", "soda_can", [-0.3, 0.0, 0.06], SIDE))
    assert r.feasible and r.n_contacts == 0
    assert np.allclose(r.joint_values, r.joint_limits[:, 1])
    assert not r.stalled.any()


def test_preshape_inside_the_object_or_below_the_table_is_infeasible(can_grasper):
    r = can_grasper.close_grasp(Grasp("inside", "soda_can", [0.0, 0.0, 0.06], SIDE))
    assert not r.feasible and r.reason.startswith("infeasible") and "object" in r.reason
    top = quat_from_axis_angle([1, 0, 0], np.pi)
    low = can_grasper.close_grasp(Grasp("low", "soda_can", [0.2, 0.0, 0.05], top))
    assert not low.feasible and "table" in low.reason


def test_batch_matches_one_at_a_time_and_is_deterministic(can_grasper):
    gs = [Grasp(f"g{i}", "soda_can", [-0.053 - 0.002 * i, 0.002 * i, 0.045 + 0.006 * i], SIDE, spread=0.3 * i)
          for i in range(6)]
    many = can_grasper.close_many(gs)
    again = can_grasper.close_many(gs)
    for a, b, g in zip(many, again, gs):
        one = can_grasper.close_grasp(g)
        for x in (b, one):
            assert np.array_equal(a.joint_values, x.joint_values)
            assert np.array_equal(a.points, x.points) and a.links == x.links


def _moved(obj: ObjectModel, rot: np.ndarray, t: np.ndarray) -> ObjectModel:
    return ObjectModel(name=obj.name, vertices=obj.vertices @ rot.T + t, faces=obj.faces,
                       parts=tuple(p @ rot.T + t for p in obj.parts), mass=obj.mass, com=rot @ obj.com + t,
                       inertia=rot @ obj.inertia @ rot.T, friction=obj.friction)


def test_rigid_motion_of_the_whole_scene_moves_the_contacts_along():
    hand, can = barrett_hand(), builtin_object("soda_can")
    params = AutograspParams(table=False)
    g = Grasp("power", "soda_can", [-0.054, 0.002, 0.055], SIDE, spread=0.1)
    a = AutoGrasper(hand, can, params, batch=1).close_grasp(g)
    q = quat_from_axis_angle([0.3, -0.5, 0.8], 0.9)
    rot = np.array([quat_rotate(q, e) for e in np.eye(3)]).T
    t = np.array([0.11, -0.07, 0.25])
    b = AutoGrasper(hand, _moved(can, rot, t), params, batch=1).close(
        rot @ g.position + t, quat_mul(mat_to_quat(rot), g.quaternion), g.spread)
    assert a.fingers_in_contact.tolist() == b.fingers_in_contact.tolist() == [0, 1, 2]
    assert np.allclose(a.joint_values, b.joint_values, atol=2e-3)
    ma, mb = a.merged(), b.merged()
    assert ma.links == mb.links
    assert np.allclose(ma.points @ rot.T + t, mb.points, atol=5e-4)
    assert np.allclose(ma.normals @ rot.T, mb.normals, atol=2e-2)


def test_a_joint_stops_only_where_its_motion_pushes_a_touching_link_into_the_object(can_grasper):
    # The simulator drives every closing joint with its own velocity servo: a joint stalls when
    # the object blocks it, i.e. when turning it would move a touching point of a link it moves
    # into the object (v . n > 0, n the contact normal into the object). Autograsp's rule (a
    # touching link stops the joints that move it; proximal touch: the distal closes on) must
    # stop joints only in that situation, or the two closings part ways.
    top = quat_from_axis_angle([1, 0, 0], np.pi)
    side = [Grasp(f"s{i}", "soda_can", [-0.054 - 0.004 * i, 0.003 * (i % 3 - 1), 0.055 + 0.005 * i], SIDE,
                  spread=0.17 * i) for i in range(4)]  # proximal links touch, distal joints close on
    above = [Grasp(f"t{i}", "soda_can", [0.0, 0.0, z], top, spread=s)
             for i, (z, s) in enumerate([(0.262, 2.47), (0.25, 1.0), (0.24, 0.5)])]  # fingertips on the rim
    gs = side + above
    checked = 0
    for g in gs:
        r = can_grasper.close_grasp(g)
        if r.table_links or not r.stalled.any():
            continue
        d = can_grasper.data
        for j in np.flatnonzero(r.stalled):
            jid = can_grasper.index.joint_ids[0, j]
            moved = {can_grasper.index.geom_link[gi] for gi in np.flatnonzero(can_grasper.index.moves[j])}
            into = [float(np.cross(d.xaxis[jid], p - d.xanchor[jid]) @ n)
                    for p, n, link in zip(r.points, r.normals, r.links) if link in moved]
            assert into and max(into) > 0, f"{g.id}: {r.joint_names[j]} stopped but is not blocked"
            checked += 1
    assert checked >= 20  # 12 proximal stops (side) + 18 whole-finger stops (above)


def test_a_finger_sweeping_just_above_the_table_still_closes_fully():
    # f1 sweeps nearly parallel to the table a fraction of a millimetre above it: the conservative
    # steps are tiny, and with too timid secant steps the closing ran out of iterations with f1
    # stuck at 85 degrees touching nothing
    g = Grasp("graze", "soda_can", [0.3393647716684213, -0.08562448102289584, 0.06877195548501636],
              [0.6365791449292642, -0.45422186203149517, -0.5419248103313238, 0.30784247959163624],
              spread=3.0524696104608338)
    r = AutoGrasper(barrett_hand(), builtin_object("soda_can"), batch=1).close_grasp(g)
    assert r.feasible and r.converged and r.n_contacts == 0
    assert np.allclose(r.joint_values, r.joint_limits[:, 1])


def test_the_index_is_read_only_and_names_every_closing_joint(can_grasper):
    ix = can_grasper.index
    assert ix.joint_names == tuple(c.joint for c in barrett_hand().closing)
    assert ix.hand_geoms.shape == (can_grasper.batch, ix.n_geoms)
    assert ix.moves.shape == (ix.n_joints, ix.n_geoms) and ix.geom_in_group.shape == (ix.n_geoms, ix.n_fingers)
    for name in ("hand_geoms", "joint_qadr", "moves", "upper", "geom_size"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(ix, name)[...] = 0
    with pytest.raises(AttributeError):
        ix.batch = 2
