"""The kinematic metrics and the contact energy, one function at a time, against hand-worked values."""

import numpy as np
import pytest

from grasplab.metrics import (
    equilateralness,
    finger_extension,
    finger_flexion,
    finger_limit,
    finger_spread,
    grasp_energy,
    grasp_volume,
    morales_finger_limit,
    parallel_symmetry,
    perpendicular_symmetry,
    polygon_equilateralness,
    skewness,
    volume_enclosed,
)
from grasplab.metrics.examples import box_object, cylinder_object
from grasplab.metrics.polygon import fingertip_contact_points, grasp_region_points

# ---------------------------------------------------------------- equilateralness


def test_equilateral_triangle_is_one_and_any_plane_orientation_works():
    a = 2 * np.pi * np.arange(3) / 3
    tri = np.column_stack([np.cos(a), np.sin(a), np.zeros(3)]) * 0.04
    assert polygon_equilateralness(tri) == pytest.approx(1.0)
    tilted = tri @ np.array([[1, 0, 0], [0, 0.6, 0.8], [0, -0.8, 0.6]]).T + [0.1, 0.2, 0.3]
    assert polygon_equilateralness(tilted) == pytest.approx(1.0)


def test_right_isosceles_triangle():
    # angles 90, 45, 45: sum |theta - 60| = 60 deg = pi/3; theta_max = 4 pi / 3 -> 1 - 1/4
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    assert polygon_equilateralness(tri) == pytest.approx(0.75)


def test_square_is_a_regular_polygon():
    sq = np.array([[1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]], dtype=float)
    assert polygon_equilateralness(sq[[0, 2, 1, 3]]) == pytest.approx(1.0)  # any input order


@pytest.mark.parametrize(
    "pts",
    [
        np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=float),  # collinear
        np.array([[0, 0, 0], [0, 0, 0], [1, 0, 0]], dtype=float),  # coincident pair
        np.zeros((3, 3)),  # all coincident
        np.zeros((2, 3)),  # too few
    ],
)
def test_degenerate_triangles_are_zero(pts):
    assert polygon_equilateralness(pts) == 0.0


def test_equilateralness_uses_the_contact_nearest_each_fingertip():
    tips = np.array([[1.0, 0, 0], [-0.5, 0.866, 0], [-0.5, -0.866, 0]])
    pts = np.vstack([tips * 0.99, [[0.0, 0.0, 0.0], [5.0, 5.0, 5.0]]])
    finger = np.array([0, 1, 2, 0, -1])  # finger 0 also touches at the origin; the palm far away
    sel = fingertip_contact_points(pts, finger, tips)
    assert np.allclose(sel, tips * 0.99)
    assert equilateralness(pts, finger, tips) == pytest.approx(1.0, abs=1e-3)


def test_fewer_than_three_fingers_touching_is_zero():
    tips = np.eye(3)
    assert equilateralness(np.eye(3)[:2], np.array([0, 1]), tips) == 0.0


# ---------------------------------------------------------------- grasp volume


def test_grasp_volume_of_a_right_prism_in_cm3():
    tips = np.array([[0, 0, 0.1], [0.1, 0, 0.1], [0, 0.1, 0.1]])  # right triangle, area 50 cm^2, 10 cm up
    v = grasp_volume(tips, np.zeros(3), np.array([0, 0, 1.0]))
    assert v == pytest.approx(500.0)


def test_grasp_volume_truncated_prism_uses_mean_height():
    tips = np.array([[0, 0, 0.03], [0.1, 0, 0.06], [0, 0.1, 0.09]])
    assert grasp_volume(tips, np.zeros(3), np.array([0, 0, 1.0])) == pytest.approx(50.0 * 6.0)


def test_grasp_volume_four_fingers_and_degenerate_cases():
    sq = np.array([[0, 0, 0.1], [0.1, 0, 0.1], [0.1, 0.1, 0.1], [0, 0.1, 0.1]])
    assert grasp_volume(sq, np.zeros(3), np.array([0, 0, 1.0])) == pytest.approx(1000.0)
    assert grasp_volume(sq[:2], np.zeros(3), np.array([0, 0, 1.0])) == 0.0
    below = sq[:3] * [1, 1, -1]
    assert grasp_volume(below, np.zeros(3), np.array([0, 0, 1.0])) == 0.0
    collinear = np.array([[0, 0, 0.1], [0.1, 0, 0.1], [0.2, 0, 0.1]])
    assert grasp_volume(collinear, np.zeros(3), np.array([0, 0, 1.0])) == 0.0


# ---------------------------------------------------------------- finger joints


def test_finger_flexion_extension_limit_and_morales():
    q = np.array([0.0, 1.22, 2.44, 0.42])
    lim = np.array([[0.0, 2.44], [0.0, 2.44], [0.0, 2.44], [0.0, 0.84]])
    jf = np.array([0, 1, 2, 2])
    flex = finger_flexion(q, lim, jf, 4)
    assert np.allclose(flex[:3], [0.0, 0.5, 0.75])
    assert np.isnan(flex[3])  # finger 3 has no joint
    assert finger_extension(flex) == pytest.approx(1.25 / 3)
    # eta = 0.5, lam = 0.5: terms 0, 0, 0.5 -> mean 1/6
    assert finger_limit(flex, 0.5, 0.5) == pytest.approx(0.5 / 3)
    # eta = 0, lam = 1 reduces to finger extension
    assert finger_limit(flex, 0.0, 1.0) == pytest.approx(finger_extension(flex))
    # Morales: q_FG = sum (e_i - eta) / lam over e_i > eta
    assert morales_finger_limit(np.array([0.2, 0.6, 0.9]), 0.5, 0.1) == pytest.approx(1.0 + 4.0)


def test_finger_values_clip_to_the_joint_range():
    flex = finger_flexion(np.array([-1.0, 9.0]), np.array([[0, 1.0], [0, 1.0]]), np.array([0, 1]), 2)
    assert np.allclose(flex, [0.0, 1.0])
    assert finger_limit(np.array([1.0, 1.0]), 0.2, 0.1) == 1.0


def test_no_finger_joints_gives_nan():
    flex = finger_flexion(np.zeros(0), np.zeros((0, 2)), np.zeros(0, dtype=int), 3)
    assert np.isnan(finger_extension(flex)) and np.isnan(finger_limit(flex))


def test_finger_spread():
    assert finger_spread(np.pi / 2, (0.0, np.pi)) == pytest.approx(0.5)
    assert finger_spread(4.0, (0.0, np.pi)) == 1.0
    assert np.isnan(finger_spread(None, None))


# ---------------------------------------------------------------- symmetry


def test_parallel_symmetry():
    obj = box_object((0.03, 0.04, 0.08))
    c, a, hv = obj.center_of_mass, obj.principal_axes[:, 0], obj.hull_vertices
    assert a @ [0, 0, 1] == pytest.approx(1.0)
    assert parallel_symmetry(np.array([[0.03, 0, 0], [-0.03, 0, 0]]), c, a, hv) == 0.0
    assert parallel_symmetry(np.array([[0.03, 0, 0.08]]), c, a, hv) == pytest.approx(0.5)
    assert parallel_symmetry(np.array([[0.03, 0, -0.04]]), c, a, hv) == pytest.approx(0.25)


def test_parallel_symmetry_normalises_by_the_side_of_an_off_centre_com():
    obj = box_object((0.03, 0.04, 0.08))
    c = np.array([0, 0, -0.04])  # COM a quarter of the way up: 0.04 below, 0.12 above
    a, hv = obj.principal_axes[:, 0], obj.hull_vertices
    assert parallel_symmetry(np.array([[0.03, 0, -0.08]]), c, a, hv) == pytest.approx(0.5)
    assert parallel_symmetry(np.array([[0.03, 0, 0.08]]), c, a, hv) == pytest.approx(0.5)
    assert parallel_symmetry(np.array([[0.03, 0, 0.02]]), c, a, hv) == pytest.approx(0.25)


def test_perpendicular_symmetry():
    cyl = cylinder_object(0.03, 0.1, 64)
    c, a, hv = cyl.center_of_mass, cyl.principal_axes[:, 0], cyl.hull_vertices
    on_surface = np.array([[0.03, 0, 0.02], [0, -0.03, -0.05]])
    assert perpendicular_symmetry(on_surface, c, a, hv) == pytest.approx(1.0)
    assert perpendicular_symmetry(np.array([[0, 0, 0.1]]), c, a, hv) == 0.5  # on the axis (cap centre)
    assert perpendicular_symmetry(np.array([[0.015, 0, 0.1]]), c, a, hv) == pytest.approx(0.75)


@pytest.mark.parametrize("seed", [0, 1])
def test_symmetry_ranges_on_random_surface_points(seed):
    rng = np.random.default_rng(seed)
    obj = box_object((0.03, 0.04, 0.08))
    p = rng.uniform(-1, 1, (50, 3)) * [0.03, 0.04, 0.08]
    for i in range(50):
        p[i, rng.integers(3)] = np.sign(rng.normal()) * [0.03, 0.04, 0.08][i % 3]
    p = np.clip(p, -np.array([0.03, 0.04, 0.08]), [0.03, 0.04, 0.08])
    args = (obj.center_of_mass, obj.principal_axes[:, 0], obj.hull_vertices)
    for k in range(50):
        assert 0.0 <= parallel_symmetry(p[k : k + 1], *args) <= 0.5
        assert 0.5 <= perpendicular_symmetry(p[k : k + 1], *args) <= 1.0


# ---------------------------------------------------------------- volume enclosed


def test_volume_enclosed_fractions():
    obj = box_object((0.03, 0.04, 0.08), n_interior=4000)
    s = obj.interior_points
    big = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float) * 0.2
    assert volume_enclosed(s, big) == 1.0
    assert volume_enclosed(s, big * 0.01 + 1.0) == 0.0  # far away
    upper = big.copy()
    upper[:, 2] = np.where(upper[:, 2] > 0, 0.2, 0.0)  # the half z > 0
    assert volume_enclosed(s, upper) == pytest.approx(0.5, abs=0.03)
    assert volume_enclosed(s, big[:3]) == 0.0  # too few points
    assert volume_enclosed(s, big * [1, 1, 0]) == 0.0  # flat region


def test_grasp_region_adds_palm_plane_projections():
    tips = np.array([[0, 0, 0.1], [0.1, 0, 0.1], [0, 0.1, 0.1]])
    region = grasp_region_points(tips, np.zeros((0, 3)), np.zeros(3), np.array([0, 0, 1.0]))
    assert region.shape == (6, 3)
    assert np.allclose(region[3:, 2], 0.0)


# ---------------------------------------------------------------- skewness


def test_skewness_angles():
    z = np.array([0, 0, 1.0])
    assert skewness(np.array([1.0, 0, 0]), z) == pytest.approx(90.0)
    assert skewness(z, z) == pytest.approx(0.0)
    assert skewness(-z, z) == pytest.approx(180.0)
    assert skewness(np.array([0, np.sqrt(0.5), np.sqrt(0.5)]), z) == pytest.approx(45.0)


# ---------------------------------------------------------------- energy


def test_energy_zero_when_touching_and_facing():
    p = np.array([[0.0, 0, 0], [0.01, 0, 0]])
    n = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    assert grasp_energy(p, n, p.copy(), -n) == pytest.approx(0.0)
    assert grasp_energy(p, n, p.copy()) == pytest.approx(0.0)  # no object normals: alignment term 0


def test_energy_distance_in_mm_and_misalignment_weight_50():
    p = np.zeros((1, 3))
    up = np.array([[0, 0, 1.0]])
    assert grasp_energy(p, up, np.array([[0, 0, 0.002]])) == pytest.approx(2.0)  # 2 mm, facing
    assert grasp_energy(p, np.array([[1.0, 0, 0]]), np.array([[0, 0, 0.002]])) == pytest.approx(2.0 + 50.0)
    assert grasp_energy(p, -up, np.array([[0, 0, 0.002]])) == pytest.approx(2.0 + 100.0)
    # mean over samples
    two = grasp_energy(np.zeros((2, 3)), np.vstack([up, up]), np.array([[0, 0, 0.002], [0, 0, 0.004]]))
    assert two == pytest.approx(3.0)


def test_triangle_fast_path_matches_the_law_of_cosines():
    rng = np.random.default_rng(11)
    for _ in range(20):
        tri = rng.normal(size=(3, 3))
        a, b, c = (np.linalg.norm(tri[(i + 1) % 3] - tri[(i + 2) % 3]) for i in range(3))  # side opposite i
        angles = [
            np.arccos((b**2 + c**2 - a**2) / (2 * b * c)),
            np.arccos((a**2 + c**2 - b**2) / (2 * a * c)),
            np.arccos((a**2 + b**2 - c**2) / (2 * a * b)),
        ]
        expect = 1 - sum(abs(t - np.pi / 3) for t in angles) / (4 * np.pi / 3)
        assert polygon_equilateralness(tri) == pytest.approx(expect, abs=1e-12)


def test_volume_enclosed_bisection_path_agrees():
    obj = box_object((0.03, 0.04, 0.08), n_interior=1000)
    s = obj.interior_points
    assert np.all(np.diff(s[:, 0]) >= 0)  # ObjectGeometry stores them sorted by x
    rng = np.random.default_rng(12)
    for _ in range(10):
        region = rng.normal(0, 0.04, (8, 3))
        assert volume_enclosed(s, region, x_sorted=True) == volume_enclosed(s, region)

