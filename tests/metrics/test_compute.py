"""compute_metrics end to end: ranges, rigid-motion invariance, NaN with reasons, batch robustness."""

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from grasplab.errors import MetricsError
from grasplab.metrics import (
    METRIC_NAMES,
    METRICS,
    EnergySamples,
    GraspMetrics,
    MetricsConfig,
    MetricsTable,
    ObjectGeometry,
    compute_metrics,
    compute_metrics_batch,
    equilateralness,
    finger_extension,
    finger_flexion,
    finger_limit,
    grasp_volume,
    parallel_symmetry,
    perpendicular_symmetry,
    skewness,
    wrench_space,
)
from grasplab.metrics.examples import box_grasp, box_mesh, box_object, cylinder_object


@pytest.fixture(scope="module")
def box():
    return box_object((0.03, 0.04, 0.08), n_interior=1500)


def _transform_energy(e: EnergySamples, r, t) -> EnergySamples:
    return EnergySamples(e.points @ r.T + t, e.normals @ r.T, e.closest @ r.T + t, e.object_normals @ r.T)


def test_result_fields_follow_metric_names(box):
    g, e = box_grasp()
    m = compute_metrics(g, box, e)
    assert tuple(f.name for f in dataclasses.fields(m))[:12] == METRIC_NAMES
    assert np.array_equal(m.values, [getattr(m, n) for n in METRIC_NAMES])
    assert GraspMetrics.from_values(m.values, m.reason).values.tolist() == m.values.tolist()


@pytest.mark.parametrize("links, palm", [(1, False), (1, True), (2, True)])
def test_values_defined_and_inside_table1_ranges(box, links, palm):
    rng = np.random.default_rng(links + 2 * palm)
    for _ in range(5):
        g, e = box_grasp(links_per_finger=links, palm_contact=palm, jitter=0.004, rng=rng, height=rng.uniform(-0.04, 0.04))
        m = compute_metrics(g, box, e)
        assert m.reason == "" and not m.volume_fallback
        v = m.values
        assert np.isfinite(v).all()
        for info, x in zip(METRICS, v):
            assert info.low - 1e-12 <= x <= info.high + 1e-12, (info.name, x)
        assert m.force_closure == (m.epsilon > 0)


def test_matches_the_wrench_contract_with_graspit_torque_scale(box):
    g, e = box_grasp()
    m = compute_metrics(g, box, e, MetricsConfig(friction=0.4))
    ws = wrench_space(g.points, g.normals, 0.4, 8, box.max_radius, center=box.center_of_mass)
    assert (m.epsilon, m.wrench_volume) == (ws.epsilon, ws.volume)
    assert box.max_radius == pytest.approx(np.linalg.norm([0.03, 0.04, 0.08]))
    assert np.allclose(box.extents, [0.16, 0.06, 0.08])  # principal axis (z) first


@pytest.mark.parametrize("seed", [0, 1])
def test_all_twelve_invariant_under_a_rigid_transform_of_the_scene(box, seed):
    rng = np.random.default_rng(seed)
    g, e = box_grasp(links_per_finger=2, jitter=0.004, rng=rng)
    r = Rotation.random(random_state=seed).as_matrix()
    t = rng.normal(0, 0.5, 3)
    a = compute_metrics(g, box, e).values
    b = compute_metrics(g.transformed(r, t), box.transformed(r, t), _transform_energy(e, r, t)).values
    assert np.allclose(a, b, rtol=1e-7, atol=1e-9)


def test_interior_grid_moves_with_the_object():
    obj = box_object((0.03, 0.04, 0.08), n_interior=500)
    r = Rotation.random(random_state=3).as_matrix()
    moved = ObjectGeometry(obj.vertices @ r.T + 1.0, r @ obj.center_of_mass + 1.0, r @ obj.principal_axes, obj.faces, n_interior=500)
    assert np.allclose(np.sort(moved.interior_points @ r, axis=0), np.sort((obj.interior_points @ r.T + 1.0) @ r, axis=0))


def test_no_contacts_gives_nan_and_a_reason_not_zeros(box):
    g, e = box_grasp()
    empty = dataclasses.replace(g, points=np.zeros((0, 3)), normals=np.zeros((0, 3)), finger=np.zeros(0, dtype=int))
    m = compute_metrics(empty, box, e)
    assert np.isnan(m.values).all() and m.reason == "no contacts" and not m.force_closure


def test_missing_energy_and_spread_are_nan_with_reasons(box):
    g, _ = box_grasp()
    no_spread = dataclasses.replace(g, spread=None, spread_limits=None)
    m = compute_metrics(no_spread, box)
    nan = {n for n, v in zip(METRIC_NAMES, m.values) if np.isnan(v)}
    assert nan == {"grasp_energy", "finger_spread"}
    assert "grasp_energy" in m.reason and "finger_spread" in m.reason


def test_non_watertight_mesh_uses_the_convex_hull_and_flags_it():
    v, f = box_mesh((0.03, 0.04, 0.08))
    obj = ObjectGeometry(v, np.zeros(3), box_object().principal_axes, f[:-2], watertight=False, n_interior=800)
    assert obj.volume_fallback and obj.volume == pytest.approx(0.06 * 0.08 * 0.16)
    g, e = box_grasp()
    m = compute_metrics(g, obj, e)
    assert m.volume_fallback and 0 < m.volume_enclosed < 1


def test_two_body_object_volume_fallback_fills_their_hull():
    v1, f1 = box_mesh((0.01, 0.01, 0.01))
    v = np.vstack([v1 - [0, 0, 0.05], v1 + [0, 0, 0.05]])
    f = np.vstack([f1, f1 + 8])
    axes = box_object().principal_axes
    obj = ObjectGeometry(v, np.zeros(3), axes, f, watertight=False, n_interior=800)
    assert obj.volume_fallback
    assert obj.volume == pytest.approx(0.02 * 0.02 * 0.12)  # the hull spans both bodies and the gap
    exact = ObjectGeometry(v, np.zeros(3), axes, f, watertight=True, n_interior=800)
    assert exact.volume == pytest.approx(2 * 0.02**3)  # two closed bodies: the ray winding counts both
    s = exact.interior_points
    in_a = np.all(np.abs(s - [0, 0, -0.05]) <= 0.01, axis=1)
    in_b = np.all(np.abs(s - [0, 0, 0.05]) <= 0.01, axis=1)
    assert len(s) > 600 and np.all(in_a | in_b) and abs(in_a.sum() - in_b.sum()) <= 0.05 * len(s)
    flipped = ObjectGeometry(v, np.zeros(3), axes, f[:, ::-1], watertight=True, n_interior=800)
    assert flipped.interior_points.shape == s.shape and np.allclose(flipped.interior_points, s)  # orientation-free


def test_flat_object_gives_defined_results():
    v = np.array([[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0], [0.05, 0.05, 0]], dtype=float)
    obj = ObjectGeometry(v, v.mean(axis=0), np.eye(3))
    g, e = box_grasp()
    m = compute_metrics(g, obj, e)
    assert np.isnan(m.volume_enclosed) and "volume_enclosed" in m.reason
    assert np.isfinite(np.delete(m.values, METRIC_NAMES.index("volume_enclosed"))).all()


def test_batch_never_stops_over_a_bad_grasp(box):
    g, e = box_grasp()
    bad = ValueError("palm frame not orthonormal")
    table = compute_metrics_batch([g, None, bad, g], box, [e, None, None, e])
    assert len(table) == 4 and table.values.shape == (4, 12)
    assert table.n_failed == 2
    assert table.reason[1] == "no contacts" and "palm frame" in table.reason[2]
    assert np.allclose(table.values[0], compute_metrics(g, box, e).values)
    assert np.allclose(table.column("epsilon")[[0, 3]], compute_metrics(g, box, e).epsilon)
    with pytest.raises(KeyError, match="valid"):
        table.column("nope")


def test_cylinder_grasp_runs(box):
    cyl = cylinder_object(0.03, 0.1, 24, n_interior=800)
    g, e = box_grasp(half_extents=(0.03, 0.03, 0.1))
    m = compute_metrics(g, cyl, e)
    assert np.isfinite(m.values).all()


# ---------------------------------------------------------------- input validation


def test_grasp_contacts_rejects_invalid_input():
    g, _ = box_grasp()
    with pytest.raises(MetricsError, match="points"):
        dataclasses.replace(g, points=np.full((4, 3), np.nan))
    with pytest.raises(MetricsError, match="normals"):
        dataclasses.replace(g, normals=np.zeros((4, 3)))
    with pytest.raises(MetricsError, match="finger"):
        dataclasses.replace(g, finger=np.array([0, 1, 7, -1]))
    with pytest.raises(MetricsError, match="palm_frame"):
        dataclasses.replace(g, palm_frame=np.ones((3, 3)))
    with pytest.raises(MetricsError, match="joint_limits"):
        dataclasses.replace(g, joint_limits=np.ones((6, 2)))
    with pytest.raises(MetricsError, match="spread"):
        dataclasses.replace(g, spread=None)
    with pytest.raises(MetricsError, match="joint_finger"):
        dataclasses.replace(g, joint_finger=np.zeros(5, dtype=int))


def test_inputs_are_frozen_and_read_only():
    g, _ = box_grasp()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.points = np.zeros((1, 3))  # type: ignore[misc]
    with pytest.raises(ValueError):
        g.points[0, 0] = 1.0
    assert np.allclose(np.linalg.norm(g.normals, axis=1), 1.0)


def test_object_geometry_rejects_invalid_input():
    v, f = box_mesh((0.01, 0.01, 0.01))
    with pytest.raises(MetricsError, match="principal_axes"):
        ObjectGeometry(v, np.zeros(3), np.diag([1.0, 1.0, -1.0]), f)
    with pytest.raises(MetricsError, match="faces"):
        ObjectGeometry(v, np.zeros(3), np.eye(3), f + 100)
    with pytest.raises(MetricsError, match="center_of_mass"):
        ObjectGeometry(v, [0, np.nan, 0], np.eye(3), f)


def test_config_and_result_checks():
    with pytest.raises(MetricsError, match="friction"):
        MetricsConfig(friction=-1.0)
    with pytest.raises(MetricsError, match="eta"):
        MetricsConfig(eta=1.0)
    with pytest.raises(MetricsError, match="reason"):
        GraspMetrics(*([np.nan] * 12))
    with pytest.raises(MetricsError, match="reason"):
        GraspMetrics.nan("")


@pytest.mark.slow
def test_batch_with_two_worker_processes_or_threads_gives_the_same_table(box):
    rng = np.random.default_rng(5)
    grasps = [box_grasp(jitter=0.003, rng=rng) for _ in range(6)]
    contacts = [g for g, _ in grasps] + [None]
    energy = [e for _, e in grasps] + [None]
    one = compute_metrics_batch(contacts, box, energy)
    for kw in ({"workers": 2}, {"threads": 2}):
        two = compute_metrics_batch(contacts, box, energy, chunk_size=2, **kw)
        assert np.array_equal(one.values, two.values, equal_nan=True)
        assert np.array_equal(one.force_closure, two.force_closure)
        assert one.reason == two.reason and one.n_failed == two.n_failed == 1
    with pytest.raises(MetricsError, match="threads"):
        compute_metrics_batch(contacts, box, energy, threads=0)


# ---------------------------------------------------------------- batch = one by one


def _one_by_one(contacts, obj, energy):
    """The reference rows: compute_metrics per grasp, the batch's NaN rows for None and errors."""
    rows = []
    for c, e in zip(contacts, energy):
        if c is None:
            rows.append(GraspMetrics.nan("no contacts", obj.volume_fallback))
        elif isinstance(c, Exception):
            rows.append(GraspMetrics.nan(f"invalid input: {c}", obj.volume_fallback))
        else:
            rows.append(compute_metrics(c, obj, e))
    return rows


def _hand_variants(g):
    """The symmetric box grasp on hands of two and four fingers (other finger-count groups)."""
    two = g.finger < 2
    jaw = dataclasses.replace(
        g, points=g.points[two], normals=g.normals[two], finger=g.finger[two], fingertips=g.fingertips[:2],
        joint_values=g.joint_values[:4], joint_limits=g.joint_limits[:4], joint_finger=g.joint_finger[:4],
    )
    tip = g.fingertips[2] + [0.0, 0.0, 0.02]
    four = dataclasses.replace(
        g, points=np.vstack([g.points, tip - [0, 0.005, 0]]), normals=np.vstack([g.normals, [0, -1.0, 0]]),
        finger=np.append(g.finger, 3), fingertips=np.vstack([g.fingertips, tip]),
    )
    return [jaw, four]


def _varied_batch():
    """Grasps of every kind the batch path treats apart, with their energy inputs."""
    rng = np.random.default_rng(11)
    contacts, energy = [], []
    for links, palm in [(1, False), (1, True), (2, True), (2, False)]:
        for _ in range(3):
            height = rng.uniform(-0.04, 0.04)
            g, e = box_grasp(links_per_finger=links, palm_contact=palm, jitter=0.004, rng=rng, height=height)
            contacts.append(g)
            energy.append(e)
    g, e = box_grasp()  # symmetric: coplanar sites, contacts level with the centre of mass

    def first(k):
        return dataclasses.replace(g, points=g.points[:k], normals=g.normals[:k], finger=g.finger[:k])

    no_joints = dataclasses.replace(
        g, joint_values=np.zeros(0), joint_limits=np.zeros((0, 2)), joint_finger=np.zeros(0, dtype=int)
    )
    no_spread = dataclasses.replace(g, spread=None, spread_limits=None)
    g2, _ = box_grasp(links_per_finger=2, height=0.03, jitter=0.004, rng=rng)
    many = dataclasses.replace(  # 3 fingertips + 13 contacts: a large region
        g2, points=np.vstack([g2.points, contacts[-1].points]), normals=np.vstack([g2.normals, contacts[-1].normals]),
        finger=np.concatenate([g2.finger, contacts[-1].finger]),
    )
    contacts += [g, first(0), first(1), first(2), no_spread, no_joints, many]
    contacts += _hand_variants(g) + [g, None, MetricsError("closing failed")]
    energy += [e] * 9 + [None] * 3  # the second symmetric grasp has no energy samples
    return contacts, energy


@pytest.mark.parametrize("kind", ["box", "cylinder", "flat"])
def test_batch_equals_compute_metrics_one_by_one(kind):
    flat = np.array([[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0], [0.05, 0.05, 0]], dtype=float)
    obj = {
        "box": lambda: box_object((0.03, 0.04, 0.08), n_interior=1500),
        "cylinder": lambda: cylinder_object(0.03, 0.1, 24, n_interior=800),
        "flat": lambda: ObjectGeometry(flat, flat.mean(axis=0), np.eye(3)),  # no interior samples
    }[kind]()
    contacts, energy = _varied_batch()
    table = compute_metrics_batch(contacts, obj, energy)
    rows = _one_by_one(contacts, obj, energy)
    assert table.reason == tuple(m.reason for m in rows)
    assert table.force_closure.tolist() == [m.force_closure for m in rows]
    assert table.volume_fallback.tolist() == [m.volume_fallback for m in rows]
    ref = np.array([m.values for m in rows])
    assert np.array_equal(np.isnan(table.values), np.isnan(ref))
    np.testing.assert_allclose(table.values, ref, rtol=1e-12, atol=1e-15)
    assert table.n_failed == sum(np.isnan(m.values).all() for m in rows)
    # chunks of any size give the same bits (nothing in a row depends on its neighbours)
    small = compute_metrics_batch(contacts, obj, energy, chunk_size=5)
    assert np.array_equal(small.values, table.values, equal_nan=True) and small.reason == table.reason


def test_batch_under_raising_float_errors_is_still_one_by_one(box):
    contacts, energy = _varied_batch()
    with np.errstate(all="raise"):
        table = compute_metrics_batch(contacts, box, energy)
        rows = _one_by_one(contacts, box, energy)
    assert table.reason == tuple(m.reason for m in rows)
    assert np.array_equal(table.values, np.array([m.values for m in rows]), equal_nan=True)


def test_one_grasp_is_its_row_of_any_batch_to_the_bit():
    """compute_metrics is compute_metrics_batch of one grasp, and each single metric its *_many
    form of one: the same bits whichever way, and whatever the grasp's batch mates are."""
    obj = box_object((0.03, 0.04, 0.08), n_interior=800)
    contacts, energy = _varied_batch()
    table = compute_metrics_batch(contacts, obj, energy)
    assert isinstance(table, MetricsTable)
    for i, (c, e) in enumerate(zip(contacts, energy)):
        one = compute_metrics(c, obj, e) if c is not None and not isinstance(c, Exception) else table.row(i)
        assert one.values.tobytes() == table.values[i].tobytes() and one.reason == table.reason[i]
        assert (one.force_closure, one.volume_fallback) == (table.force_closure[i], table.volume_fallback[i])
        if c is None or isinstance(c, Exception) or c.n_contacts == 0:
            continue
        axis, com, hv = obj.principal_axes[:, 0], obj.center_of_mass, obj.hull_vertices
        flex = finger_flexion(c.joint_values, c.joint_limits, c.joint_finger, c.n_fingers)
        singles = {
            "equilateralness": equilateralness(c.points, c.finger, c.fingertips),
            "grasp_volume": grasp_volume(c.fingertips, c.palm_position, c.palm_frame[:, 2]),
            "finger_extension": finger_extension(flex),
            "finger_limit": finger_limit(flex),
            "parallel_symmetry": parallel_symmetry(c.points, com, axis, hv),
            "perpendicular_symmetry": perpendicular_symmetry(c.points, com, axis, hv),
            "skewness": skewness(c.palm_frame[:, 1], axis),
        }
        for name, value in singles.items():
            assert np.array_equal(value, table.column(name)[i], equal_nan=True), name
