"""Closed-form three-contact wrench hull: against qhull without joggle, brute force and an LP."""

from itertools import combinations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from grasplab.metrics import contact_wrenches, wrench_space
from grasplab.metrics.hull3 import three_cone_quality
from grasplab.metrics.wrench import RELATIVE_TOLERANCE


def _cylinder_contacts(rng, radius=0.033, half_height=0.05):
    """Three contacts on the side of a cylinder along z, normals into it (a typical autograsp)."""
    ang = rng.uniform(0, 2 * np.pi, 3)
    z = rng.uniform(-half_height, half_height, 3)
    p = np.stack([radius * np.cos(ang), radius * np.sin(ang), z], axis=1)
    n = -np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    return p, n


def _random_contacts(rng):
    """Three contacts anywhere with normals tilted at random (general position)."""
    p = rng.uniform(-0.05, 0.05, (3, 3))
    n = -p / np.linalg.norm(p, axis=1, keepdims=True) + 0.5 * rng.normal(size=(3, 3))
    return p, n / np.linalg.norm(n, axis=1, keepdims=True)


def _exact_qhull(w):
    """epsilon (GraspIt! style, 0 when not force closure) and volume of an unjoggled qhull hull
    with scipy's default options for 6-D (Qx, exact pre-merges): the slow reference."""
    hull = ConvexHull(w)
    eps = -float(np.max(hull.equations[:, -1]))
    scale = float(np.max(np.linalg.norm(w, axis=1)))
    return (eps if eps > RELATIVE_TOLERANCE * scale else 0.0), float(hull.volume)


def _cones(p, n, mu, edges, scale):
    return contact_wrenches(p, n, mu, edges, scale).reshape(3, edges, 6)


@pytest.mark.parametrize("edges", [3, 4, 6, 8, 12])
@pytest.mark.parametrize("make", [_cylinder_contacts, _random_contacts])
def test_matches_unjoggled_qhull(edges, make):
    rng = np.random.default_rng(edges)
    used = closure = 0
    for _ in range(25):
        p, n = make(rng)
        mu = float(rng.choice([0.2, 0.5, 1.0]))
        w = _cones(p, n, mu, edges, 0.08)
        scale = float(np.max(np.linalg.norm(w.reshape(-1, 6), axis=1)))
        got = three_cone_quality(w, RELATIVE_TOLERANCE * scale)
        if got is None:
            continue
        used += 1
        eps, vol = _exact_qhull(w.reshape(-1, 6))
        assert got[1] == pytest.approx(vol, rel=1e-9)
        assert got[0] == pytest.approx(eps, rel=1e-9, abs=1e-12)
        closure += eps > 0
    assert used >= 20  # the closed form must really be exercised, not fall back
    if make is _cylinder_contacts:
        assert closure > 0  # and on force-closure grasps, where epsilon is not 0


def _brute_force_epsilon(w):
    """Nearest supporting hyperplane through any six of the m points (exhaustive, C(m, 6))."""
    m = w.shape[0]
    best = np.inf
    for idx in combinations(range(m), 6):
        x = w[list(idx)]
        _, s, vt = np.linalg.svd(x[1:] - x[0])
        if s[-1] < 1e-12 * s[0]:
            continue  # the six points do not span a hyperplane
        u = vt[-1]  # null vector of the five differences: the hyperplane's normal
        h = float(u @ x[0])
        side = w @ u - h
        if np.all(side >= -1e-12):
            h = -h  # all points on the other side: flip the normal outward
        elif not np.all(side <= 1e-12):
            continue  # points on both sides: not a supporting hyperplane
        best = min(best, h)
    return max(best, 0.0)


@pytest.mark.parametrize("seed", range(4))
def test_epsilon_matches_brute_force_over_all_hyperplanes(seed):
    rng = np.random.default_rng(100 + seed)
    p, n = _random_contacts(rng)
    w = _cones(p, n, 1.0, 4, 0.06)  # 12 wrenches: 924 six-point hyperplanes
    scale = float(np.max(np.linalg.norm(w.reshape(-1, 6), axis=1)))
    got = three_cone_quality(w, RELATIVE_TOLERANCE * scale)
    assert got is not None
    ref = _brute_force_epsilon(w.reshape(-1, 6))
    assert got[0] == pytest.approx(ref if ref > RELATIVE_TOLERANCE * scale else 0.0, rel=1e-9, abs=1e-12)


def _ray_length(w, u):
    """Largest t with t u in conv(w): one LP (GraspIt!/Dex-Net compute epsilon from facets; this
    is an independent check: every ray is at least epsilon long, the one along the nearest
    facet's normal exactly epsilon)."""
    m = w.shape[0]
    a_eq = np.vstack([np.column_stack([w.T, -u]), np.r_[np.ones(m), 0.0]])
    b_eq = np.r_[np.zeros(6), 1.0]
    res = linprog(np.r_[np.zeros(m), -1.0], A_eq=a_eq, b_eq=b_eq, bounds=[(0, None)] * (m + 1), method="highs")
    assert res.status == 0
    return -res.fun


def test_epsilon_agrees_with_lp_ray_shooting():
    rng = np.random.default_rng(7)
    done = 0
    while done < 3:
        p, n = _cylinder_contacts(rng)
        w = _cones(p, n, 1.0, 8, 0.08)
        flat = w.reshape(-1, 6)
        got = three_cone_quality(w, RELATIVE_TOLERANCE * float(np.max(np.linalg.norm(flat, axis=1))))
        if got is None or got[0] <= 1e-6:
            continue
        hull = ConvexHull(flat)
        nearest = hull.equations[np.argmax(hull.equations[:, -1]), :6]
        assert _ray_length(flat, nearest) == pytest.approx(got[0], rel=1e-7)
        for u in rng.normal(size=(20, 6)):
            assert _ray_length(flat, u / np.linalg.norm(u)) >= got[0] * (1 - 1e-9)
        done += 1


def test_parallel_normals_are_not_general_position_and_fall_back():
    # thumb on +y, two fingers on -y of a box: all tangent forces lie in the x-z plane, so the
    # six tangent wrenches span five dimensions and the closed form does not apply
    p = np.array([[0.0, 0.04, 0.0], [0.01, -0.04, 0.03], [-0.01, -0.04, -0.03]])
    n = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    w = _cones(p, n, 0.5, 8, 0.09)
    assert three_cone_quality(w, 1e-12) is None
    ws = wrench_space(p, n, 0.5, torque_scale=0.09)
    eps, vol = _exact_qhull(w.reshape(-1, 6))
    assert ws.volume == pytest.approx(vol, rel=1e-6) and ws.epsilon == pytest.approx(eps, rel=1e-6)


def test_symmetric_grasp_with_ties_falls_back_or_agrees():
    # three contacts 120 degrees apart at one height: symmetric, facets may tie
    ang = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
    p = 0.03 * np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    ws = wrench_space(p, -p / 0.03, 0.5, torque_scale=0.03)
    eps, vol = _exact_qhull(contact_wrenches(p, -p / 0.03, 0.5, 8, 0.03))
    assert ws.volume == pytest.approx(vol, rel=1e-6)
    assert ws.epsilon == pytest.approx(eps, rel=1e-6, abs=1e-12)


def test_public_contract_uses_the_closed_form_and_keeps_results():
    rng = np.random.default_rng(3)
    for _ in range(10):
        p, n = _cylinder_contacts(rng)
        ws = wrench_space(p, n, 0.5, edges=8, torque_scale=0.05)
        eps, vol = _exact_qhull(contact_wrenches(p, n, 0.5, 8, 0.05))
        assert ws.volume == pytest.approx(vol, rel=1e-9)
        assert ws.epsilon == pytest.approx(eps, rel=1e-9, abs=1e-12)
        assert ws.force_closure == (eps > 0) and ws.n_wrenches == 24 and ws.reason == ""


def test_per_contact_friction_and_many_edges():
    rng = np.random.default_rng(11)
    p, n = _cylinder_contacts(rng)
    mu = np.array([0.3, 0.8, 1.2])
    w = contact_wrenches(p, n, mu, 8, 0.07)
    scale = float(np.max(np.linalg.norm(w, axis=1)))
    got = three_cone_quality(w.reshape(3, 8, 6), RELATIVE_TOLERANCE * scale)
    assert got is not None
    eps, vol = _exact_qhull(w)
    assert got[0] == pytest.approx(eps, rel=1e-9, abs=1e-12) and got[1] == pytest.approx(vol, rel=1e-9)
    many = contact_wrenches(p, n, 0.5, 32, 0.07).reshape(3, 32, 6)
    assert three_cone_quality(many, 0.0) is None  # e^3 candidates: qhull is the cheaper one here
