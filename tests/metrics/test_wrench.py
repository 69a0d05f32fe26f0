"""Wrench space: closed forms, invariances, degenerate input, batch path, input errors."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from grasplab.errors import MetricsError
import grasplab.metrics.wrench as wrench_module
from grasplab.metrics import contact_wrenches, wrench_space, wrench_space_batch
from grasplab.metrics.wrench import WrenchSpace


def _unit(a):
    a = np.asarray(a, dtype=float)
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _random_box_contacts(rng, k, half=(0.03, 0.04, 0.08)):
    """k contact points on the faces of a centred box, normals into the box."""
    h = np.asarray(half)
    face = rng.integers(0, 6, k)
    ax, sg = face % 3, np.where(face < 3, 1.0, -1.0)
    p = rng.uniform(-1, 1, (k, 3)) * h
    p[np.arange(k), ax] = sg * h[ax]
    n = np.zeros((k, 3))
    n[np.arange(k), ax] = -sg
    return p, n


def _grasp_contacts(rng, half=(0.03, 0.04, 0.08)):
    """A thumb on +y, two fingers on -y and a palm contact on +x, at random spots on the faces."""
    hx, hy, hz = half
    u = lambda lo, hi: rng.uniform(lo, hi)  # noqa: E731
    p = np.array(
        [
            [u(-hx, hx), hy, u(-hz / 2, hz / 2)],
            [u(-hx, hx), -hy, u(0.2 * hz, 0.6 * hz)],
            [u(-hx, hx), -hy, u(-0.6 * hz, -0.2 * hz)],
            [hx, u(-hy, hy), u(-hz / 2, hz / 2)],
        ]
    )
    n = np.array([[0, -1.0, 0], [0, 1.0, 0], [0, 1.0, 0], [-1.0, 0, 0]])
    return p, n


# ---------------------------------------------------------------- closed forms


def test_tetrahedron_forces_only_frictionless_is_one_third():
    v = _unit([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]])
    ws = wrench_space(v, -v, 0.0, forces_only=True)
    assert ws.epsilon == pytest.approx(1 / 3, abs=1e-8)
    # regular tetrahedron with circumradius 1: volume 8 / (9 sqrt 3)
    assert ws.volume == pytest.approx(8 / (9 * np.sqrt(3)), rel=1e-8)
    assert ws.force_closure and ws.dimension == 3 and ws.n_wrenches == 4 and ws.reason == ""


def test_octahedron_forces_only_frictionless_is_inverse_sqrt3():
    v = np.vstack([np.eye(3), -np.eye(3)])
    ws = wrench_space(v, -v, 0.0, forces_only=True)
    assert ws.epsilon == pytest.approx(1 / np.sqrt(3), abs=1e-8)
    assert ws.volume == pytest.approx(4 / 3, rel=1e-8)
    assert ws.force_closure


def test_frictionless_contacts_on_a_sphere_have_no_torque_so_epsilon_zero():
    rng = np.random.default_rng(1)
    p = _unit(rng.normal(size=(30, 3))) * 0.05
    ws = wrench_space(p, -p, 0.0, torque_scale=0.05)
    assert ws.epsilon == 0.0 and ws.volume == 0.0 and not ws.force_closure
    assert "flat" in ws.reason


@pytest.mark.parametrize("mu", [0.3, 1.0, 3.0])
def test_two_antipodal_hard_finger_contacts_resist_no_torque_about_their_axis(mu):
    p = np.array([[0.0, 0.0, 0.04], [0.0, 0.0, -0.04]])
    ws = wrench_space(p, -p, mu, torque_scale=0.04)
    assert ws.epsilon == 0.0 and ws.volume == 0.0 and not ws.force_closure


def test_torque_scale_does_not_change_the_force_space():
    rng = np.random.default_rng(2)
    p, n = _random_box_contacts(rng, 5)
    a = wrench_space(p, n, 0.5, torque_scale=0.1, forces_only=True)
    b = wrench_space(p, n, 0.5, torque_scale=7.0, forces_only=True)
    assert a.epsilon == pytest.approx(b.epsilon, rel=1e-9)
    assert a.volume == pytest.approx(b.volume, rel=1e-9)


def test_matches_an_unperturbed_qhull_hull():
    """The small fixed joggle changes epsilon and volume by far less than 1e-7."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        p, n = _random_box_contacts(rng, 5)
        w = contact_wrenches(p, n, 0.6, 8, 0.09)
        hull = ConvexHull(w)  # scipy's default options (Qbb Qc Qz Qx), no joggle
        off = hull.equations[:, -1].max()
        ref_eps = -off if off < 0 else 0.0
        ws = wrench_space(p, n, 0.6, 8, 0.09)
        assert ws.epsilon == pytest.approx(ref_eps, abs=1e-9)
        assert ws.volume == pytest.approx(hull.volume, rel=1e-7)


def test_cone_edges_have_unit_normal_component_and_friction_radius():
    p = np.array([[0.0, 0.0, 0.05]])
    n = np.array([[0.0, 0.0, -2.0]])  # rescaled to unit
    w = contact_wrenches(p, n, 0.4, edges=6, forces_only=True)
    assert w.shape == (6, 3)
    assert np.allclose(w[:, 2], -1.0)
    assert np.allclose(np.linalg.norm(w[:, :2], axis=1), 0.4)


def test_mixed_frictionless_and_frictional_contacts():
    p = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, -0.05]])
    n = -p
    w = contact_wrenches(p, n, [0.0, 0.5], edges=8)
    assert w.shape == (1 + 8, 6)


# ---------------------------------------------------------------- invariances


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_invariant_under_a_rigid_transform_of_the_whole_scene(seed):
    rng = np.random.default_rng(seed)
    p, n = _grasp_contacts(rng)
    c = rng.normal(0, 0.005, 3)
    r = Rotation.random(random_state=seed).as_matrix()
    t = rng.normal(0, 0.3, 3)
    a = wrench_space(p, n, 0.5, 8, 0.1, center=c)
    b = wrench_space(p @ r.T + t, n @ r.T, 0.5, 8, 0.1, center=r @ c + t)
    assert a.epsilon > 0
    assert b.epsilon == pytest.approx(a.epsilon, rel=1e-7, abs=1e-10)
    assert b.volume == pytest.approx(a.volume, rel=1e-7)
    assert a.force_closure == b.force_closure


def test_invariant_for_contacts_through_the_centre_of_a_sphere():
    """Sphere contacts: p - c is parallel to n, so the tangent basis falls back to the centroid."""
    rng = np.random.default_rng(4)
    p = _unit(rng.normal(size=(4, 3))) * 0.05
    r = Rotation.random(random_state=4).as_matrix()
    a = wrench_space(p, -p, 0.7, 8, 0.05)
    b = wrench_space(p @ r.T, -p @ r.T, 0.7, 8, 0.05)
    assert b.epsilon == pytest.approx(a.epsilon, rel=1e-7, abs=1e-10)
    assert b.volume == pytest.approx(a.volume, rel=1e-7)


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_epsilon_and_volume_non_decreasing_in_friction(seed):
    rng = np.random.default_rng(seed)
    p, n = _grasp_contacts(rng)
    eps = [wrench_space(p, n, mu, 8, 0.1).epsilon for mu in np.linspace(0, 1.5, 11)]
    vol = [wrench_space(p, n, mu, 8, 0.1).volume for mu in np.linspace(0, 1.5, 11)]
    assert np.all(np.diff(eps) >= -1e-9)
    assert np.all(np.diff(vol) >= -1e-9)
    assert eps[-1] > 0


# ---------------------------------------------------------------- degenerate input


def test_no_contacts():
    ws = wrench_space(np.zeros((0, 3)), np.zeros((0, 3)), 0.5)
    assert (ws.epsilon, ws.volume, ws.force_closure) == (0.0, 0.0, False)
    assert ws.reason == "no contacts"


def test_fewer_than_seven_wrenches_in_6d():
    p, n = _random_box_contacts(np.random.default_rng(8), 6)
    ws = wrench_space(p, n, 0.0)  # frictionless: 6 wrenches
    assert (ws.epsilon, ws.volume, ws.force_closure) == (0.0, 0.0, False)
    assert "fewer" in ws.reason


def test_fewer_than_four_forces_in_3d():
    ws = wrench_space(np.eye(3), -np.eye(3), 0.0, forces_only=True)
    assert (ws.epsilon, ws.volume, ws.force_closure) == (0.0, 0.0, False)


def test_coincident_contacts_give_a_flat_hull():
    p = np.tile([[0.03, 0.0, 0.0]], (5, 1))
    n = np.tile([[-1.0, 0.0, 0.0]], (5, 1))
    ws = wrench_space(p, n, 0.5)
    assert (ws.epsilon, ws.volume, ws.force_closure) == (0.0, 0.0, False)
    assert "flat" in ws.reason


def test_one_contact_is_never_force_closure():
    ws = wrench_space([[0.0, 0.0, 0.05]], [[0.0, 0.0, -1.0]], 1.0, forces_only=True)
    # the edge forces (unit normal component) span only the plane of the cone's rim
    assert (ws.epsilon, ws.volume, ws.force_closure) == (0.0, 0.0, False)


def test_nearly_flat_inputs_never_raise():
    rng = np.random.default_rng(9)
    p, n = _random_box_contacts(rng, 4)
    for scale in (1e-3, 1e-6, 1e-9, 1e-12):
        q = p.copy()
        q[:, 0] *= scale  # squash toward a plane
        ws = wrench_space(q, n, 0.5)
        assert ws.epsilon >= 0 and ws.volume >= 0


def test_epsilon_is_zero_not_minus_one_when_not_force_closure():
    p = np.array([[0.0, 0.0, 0.04], [0.0, 0.0, 0.04 - 1e-3], [0.01, 0.0, 0.04], [0.0, 0.01, 0.04]])
    n = np.tile([[0.0, 0.0, -1.0]], (4, 1))  # all push the same way
    ws = wrench_space(p, n, 0.3)
    assert ws.epsilon == 0.0 and not ws.force_closure


# ---------------------------------------------------------------- batch


def test_batch_matches_single_calls_with_padding():
    rng = np.random.default_rng(10)
    counts = np.array([3, 5, 0, 4, 2])
    nmax = counts.max()
    P = np.full((5, nmax, 3), np.nan)
    N = np.full((5, nmax, 3), np.nan)
    singles = []
    mus = np.array([0.5, 0.3, 0.5, 0.0, 1.0])
    centers = rng.normal(0, 0.003, (5, 3))
    for g, k in enumerate(counts):
        p, n = _random_box_contacts(rng, k)
        P[g, :k], N[g, :k] = p, n
        singles.append(wrench_space(p, n, mus[g], 8, 0.1, center=centers[g]))
    batch = wrench_space_batch(P, N, mus, 8, 0.1, center=centers, counts=counts)
    assert len(batch) == 5
    for g, s in enumerate(singles):
        assert batch.epsilon[g] == pytest.approx(s.epsilon, rel=1e-12, abs=1e-15)
        assert batch.volume[g] == pytest.approx(s.volume, rel=1e-12, abs=1e-15)
        assert batch.force_closure[g] == s.force_closure
        assert batch.reason[g] == s.reason
        assert batch[g].epsilon == batch.epsilon[g]
    threaded = wrench_space_batch(P, N, mus, 8, 0.1, center=centers, counts=counts, threads=2)
    assert np.array_equal(threaded.epsilon, batch.epsilon) and np.array_equal(threaded.volume, batch.volume)
    assert threaded.reason == batch.reason


def test_batch_closed_form_three_contacts_matches_single_calls(monkeypatch):
    """Three-contact grasps go through the batched closed form (grasps of 3, 4 and 2 contacts
    and a frictionless one mixed in): the same values as one call each."""
    rng = np.random.default_rng(11)
    counts = np.array([3, 3, 4, 3, 2, 3, 3, 3])
    mus = np.array([1.0, 0.3, 1.0, 0.0, 1.0, 1.5, 1.2, 1.5])
    P = np.zeros((len(counts), 4, 3))
    N = np.zeros((len(counts), 4, 3))
    singles = []
    for g, k in enumerate(counts):
        ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(k) / k + rng.normal(0, 0.3, k)
        p = np.stack([0.03 * np.cos(ang), 0.03 * np.sin(ang), rng.uniform(-0.05, 0.05, k)], axis=1)
        n = -np.stack([np.cos(ang), np.sin(ang), 0.1 * rng.normal(size=k)], axis=1)
        P[g, :k], N[g, :k] = p, n
        singles.append(wrench_space(p, n, mus[g], 8, 0.1))
    per_grasp = []
    real = wrench_module._hull_quality
    monkeypatch.setattr(wrench_module, "_hull_quality", lambda w: per_grasp.append(w.shape[0]) or real(w))
    batch = wrench_space_batch(P, N, mus, 8, 0.1, counts=counts)
    assert per_grasp.count(3 * 8) <= 1  # qhull for at most one of the six frictional three-contact grasps
    assert per_grasp.count(4 * 8) == 1  # and for the four-contact grasp
    assert sum(s.force_closure for s in singles) >= 2  # epsilon is really compared, not only zeros
    for g, s in enumerate(singles):
        assert batch.epsilon[g] == pytest.approx(s.epsilon, rel=1e-12, abs=1e-15)
        assert batch.volume[g] == pytest.approx(s.volume, rel=1e-12, abs=1e-15)
        assert batch.reason[g] == s.reason


def test_batch_rejects_bad_shapes():
    with pytest.raises(MetricsError, match="points"):
        wrench_space_batch(np.zeros((2, 3)), np.zeros((2, 3)), 0.5)
    with pytest.raises(MetricsError, match="counts"):
        wrench_space_batch(np.zeros((2, 3, 3)), np.ones((2, 3, 3)), 0.5, counts=[4, 1])
    with pytest.raises(MetricsError, match="threads"):
        wrench_space_batch(np.zeros((2, 3, 3)), np.ones((2, 3, 3)), 0.5, threads=0)


# ---------------------------------------------------------------- invalid input


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(points=[[0, 0, np.nan]], normals=[[0, 0, -1]], friction=0.5), "points"),
        (dict(points=[[0, 0, 1]], normals=[[0, 0, 0]], friction=0.5), "normals"),
        (dict(points=[[0, 0, 1, 2]], normals=[[0, 0, -1]], friction=0.5), "points"),
        (dict(points=[[0, 0, 1]], normals=[[0, 0, -1], [0, 0, 1]], friction=0.5), "normals"),
        (dict(points=[[0, 0, 1]], normals=[[0, 0, -1]], friction=-0.1), "friction"),
        (dict(points=[[0, 0, 1]], normals=[[0, 0, -1]], friction=np.nan), "friction"),
        (dict(points=[[0, 0, 1]], normals=[[0, 0, -1]], friction=0.5, edges=2), "edges"),
        (dict(points=[[0, 0, 1]], normals=[[0, 0, -1]], friction=0.5, torque_scale=0.0), "torque_scale"),
        (dict(points=[[0, 0, 1]], normals=[[0, 0, -1]], friction=0.5, center=[0, 0]), "center"),
    ],
)
def test_invalid_input_raises_metrics_error(kwargs, match):
    with pytest.raises(MetricsError, match=match):
        wrench_space(**kwargs)


def test_result_checks_itself():
    with pytest.raises(MetricsError):
        WrenchSpace(-1.0, 0.0, False, 6, 0)
    with pytest.raises(MetricsError):
        WrenchSpace(0.1, 0.0, False, 6, 0)


def test_duplicated_contacts_leave_the_hull_unchanged():
    rng = np.random.default_rng(13)
    p, n = _grasp_contacts(rng)
    a = wrench_space(p, n, 0.5, 8, 0.1)
    b = wrench_space(np.vstack([p, p[:2]]), np.vstack([n, n[:2]]), 0.5, 8, 0.1)
    assert b.epsilon == pytest.approx(a.epsilon, rel=1e-9) and b.volume == pytest.approx(a.volume, rel=1e-9)
