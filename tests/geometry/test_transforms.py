"""Quaternions (w, x, y, z) through scipy's Rotation: the convention, against closed forms and MuJoCo."""

import mujoco
import numpy as np
import pytest

from grasplab.geometry.transforms import (compose, invert, mat_to_quat, quat_angle, quat_conj, quat_from_axis_angle,
                                          quat_mul, quat_rotate, quat_to_mat)


def _hamilton(a, b):
    """The Hamilton product written out (w first): an independent reference."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


@pytest.fixture(scope="module")
def quats():
    q = np.random.default_rng(7).normal(size=(40, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_order_is_scalar_first_like_mujoco(quats):
    for a, b in zip(quats, quats[::-1]):
        ref = np.zeros(4)
        mujoco.mju_mulQuat(ref, a, b)
        assert np.allclose(quat_mul(a, b), ref, atol=1e-12)
        assert np.allclose(quat_mul(a, b), _hamilton(a, b), atol=1e-12)
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, a)
        assert np.allclose(quat_to_mat(a), mat.reshape(3, 3), atol=1e-12)
        v = np.array([0.3, -1.2, 0.7])
        rv = np.zeros(3)
        mujoco.mju_rotVecQuat(rv, v, a)
        assert np.allclose(quat_rotate(a, v), rv, atol=1e-12)
    # 90 degrees about z: w = cos 45 deg first, and x goes to y
    q = quat_from_axis_angle([0, 0, 2.0], np.pi / 2)
    assert np.allclose(q, [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=1e-15)
    assert np.allclose(quat_rotate(q, [1.0, 0, 0]), [0, 1, 0], atol=1e-15)


def test_batches_signs_and_inverses(quats):
    batch = quat_mul(quats, quats[::-1])
    assert batch.shape == (40, 4)
    assert np.allclose(batch, [_hamilton(a, b) for a, b in zip(quats, quats[::-1])], atol=1e-12)
    assert np.allclose(quat_conj(quats), quats * [1, -1, -1, -1], atol=1e-15)  # sign kept, not made canonical
    for q in quats:
        back = mat_to_quat(quat_to_mat(q))
        assert back[0] >= 0 and np.allclose(back, q if q[0] >= 0 else -q, atol=1e-12)
    p, q = np.array([0.1, -0.2, 0.3]), quats[0]
    pi, qi = invert(p, q)
    p0, q0 = compose(p, q, pi, qi)
    assert np.allclose(p0, 0, atol=1e-15) and quat_angle(q0, [1, 0, 0, 0]) < 1e-12
    assert quat_angle(quat_from_axis_angle([1, 1, 0], 0.4), [1, 0, 0, 0]) == pytest.approx(0.4, abs=1e-12)


def test_read_only_inputs_are_accepted():
    q = quat_from_axis_angle([0, 1, 0], 0.5)
    v = np.array([1.0, 2.0, 3.0])
    q.setflags(write=False)
    v.setflags(write=False)
    assert quat_rotate(q, v).shape == (3,)
    assert compose(v, q, v, q)[0].shape == (3,)
