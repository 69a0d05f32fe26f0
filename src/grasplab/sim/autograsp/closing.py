"""The closing loop: every copy's fingers close, step by step, until each joint stops.

From the preshape, every closing joint of every finger turns at its closing speed (so coupled
joints keep their ratio, e.g. the BarrettHand's distal = 0.344 x proximal) while a joint stops
as soon as any link it moves touches the object (or the table) within the tolerance, or
reaches its upper limit. A proximal link that touches stops its proximal joint while the
distal joint closes on; a distal link that touches stops the whole finger. Fingers close
independently of each other.

Each step is sized by the distances MuJoCo reports: a step moves no point of a link farther
than the link's distance to the object (conservative advancement, with a secant guess near
contact), and a step that still overshoots by more than the tolerance is taken back and
halved (bisection) until the link lands within the tolerance. All copies step together: the
per-step work is one set of array operations over (copies, joints, geoms).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from grasplab.sim.autograsp.contacts import geom_distances, infeasible_reason
from grasplab.sim.autograsp.index import HandIndex
from grasplab.sim.autograsp.model import park_position
from grasplab.sim.autograsp.result import AutograspParams

__all__ = ["Closing", "close_fingers", "park"]

# A secant step toward contact (time to reach the surface at the last observed approach rate)
# may be at most this many conservative-advancement steps (distance / fastest point speed). At 4,
# a fingertip sweeping nearly parallel to the table a fraction of a millimetre above it advanced
# by ~1 mrad a step and could stop mid-air at max_iterations (3 of 900 benchmark grasps); at 16
# all 900 converge, p99 iterations 103 -> 77, and every other grasp ends within 0.02 deg.
SECANT_CLIP = 16.0
_AT_LIMIT = 1e-12  # [rad or m] a joint this close to its closed limit has reached it


def park(d: mujoco.MjData, ix: HandIndex, b: int) -> None:
    """Move hand copy ``b`` out of every collision query."""
    d.mocap_pos[ix.mocap[b]] = park_position(b)
    d.mocap_quat[ix.mocap[b]] = [1.0, 0.0, 0.0, 0.0]


@dataclass(frozen=True)
class Closing:
    """How the copies closed (B copies, J closing joints).

    Attributes:
        q: (B, J) final closing-joint values [rad or m].
        stalled: (B, J) the joint stopped at a contact (else at its limit, or never moved).
        iterations: (B,) closing iterations of each copy.
        converged: (B,) every joint stopped within ``max_iterations``.
        infeasible: (B,) the preshape penetrated deeper than ``infeasible_depth``, or the copy
            held no grasp.
        reasons: B texts, "infeasible: ..." for an infeasible grasp, else "".
    """

    q: np.ndarray
    stalled: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    infeasible: np.ndarray
    reasons: tuple


def close_fingers(m: mujoco.MjModel, d: mujoco.MjData, ix: HandIndex, params: AutograspParams, k: int) -> Closing:
    """Close the first ``k`` hand copies, placed at their preshaped poses (the rest parked).

    Finished copies are parked as they finish, so the collision queries of the others get
    cheaper; the data is left at the last step.
    """
    tol, margin = params.tolerance, params.margin
    B, J, G, F = ix.batch, ix.n_joints, ix.n_geoms, ix.n_fingers
    q = d.qpos[ix.joint_qadr].copy()
    gap = geom_distances(m, d, ix, margin)  # (B, G) distance of each hand geom to the object or table
    # feasibility at the preshape: object and table pairs separately for the message
    infeasible = np.zeros(B, dtype=bool)
    infeasible[k:] = True  # copies without a grasp
    reasons = [""] * B
    for b in np.flatnonzero(gap[:k].min(axis=1) < -params.infeasible_depth):
        reasons[b] = infeasible_reason(d, ix, b, gap[b], params.infeasible_depth)
        infeasible[b] = True
    active = (q < ix.upper - _AT_LIMIT) & ~infeasible[:, None]  # (B, J) joints still closing
    stalled = np.zeros((B, J), dtype=bool)
    bracket = np.full((B, F), np.inf)  # bisection: the contact lies within this closing time
    last_step = np.zeros((B, F))  # closing time of each finger's last step
    gap_before = np.full((B, G), margin)
    moved = np.zeros((B, G), dtype=bool)  # geoms the last step moved
    q_before = q.copy()
    iterations = np.zeros(B, dtype=np.int64)
    done = ~active.any(axis=1)
    for b in np.flatnonzero(done):
        park(d, ix, b)
    group_of_geom = np.maximum(ix.geom_group, 0)
    in_group = ix.geom_group >= 0
    geom_in_group = ix.geom_in_group.astype(np.int8)
    joint_in_group = ix.joint_in_group.astype(np.int8)
    moves = ix.moves.astype(np.int8)
    it = 0
    converged = np.ones(B, dtype=bool)
    while True:
        # a step that overshot (a moved link deeper than the tolerance) is taken back
        overshot = moved & (gap < -tol)
        if overshot.any():
            finger_back = (overshot.astype(np.int8) @ geom_in_group) > 0  # (B, F)
            q = np.where(finger_back[:, ix.joint_group], q_before, q)
            bracket = np.where(finger_back, last_step, bracket)
            last_step = np.where(finger_back, 0.0, last_step)
            gap = np.where(finger_back[:, group_of_geom] & in_group, gap_before, gap)
            d.qpos[ix.joint_qadr] = q
        touching = gap <= tol
        stop = ((touching.astype(np.int8) @ moves.T) > 0) & active
        if stop.any():
            stalled |= stop
            active &= ~stop
            finger_stopped = (stop.astype(np.int8) @ joint_in_group) > 0
            bracket[finger_stopped] = np.inf  # the finger's moving set changed: new bracket
            last_step[finger_stopped] = 0.0
        active &= q < ix.upper - _AT_LIMIT
        now_done = ~active.any(axis=1) & ~done
        if now_done.any():
            for b in np.flatnonzero(now_done):
                park(d, ix, b)
            done |= now_done
        if done.all():
            break
        if it >= params.max_iterations:
            converged[~done] = False
            break
        it += 1
        iterations[~done] += 1
        step_time, moved = _step_times(d, ix, params, active, gap, gap_before, last_step, bracket)
        q_before = q.copy()
        gap_before = gap
        q = np.minimum(q + np.where(active, ix.speed * step_time[:, ix.joint_group], 0.0), ix.upper)
        bracket = np.where(np.isfinite(bracket), bracket - step_time, bracket)
        last_step = step_time
        d.qpos[ix.joint_qadr] = q
        gap = geom_distances(m, d, ix, margin, (active.astype(np.int8) @ moves) > 0)
    return Closing(q, stalled, iterations, converged, infeasible, tuple(reasons))


def _geom_speeds(d: mujoco.MjData, ix: HandIndex, active: np.ndarray) -> np.ndarray:
    """(B, G) bound on the speed of any point of each hand geom [m per unit closing time] while
    the ``active`` (B, J) joints turn: per hinge, its speed times the lever from its anchor to
    the farthest point of the geom (centre distance + bounding radius); per slide, its speed."""
    anchor = d.xanchor[ix.joint_ids]  # (B, J, 3)
    centre = d.geom_xpos[ix.hand_geoms]  # (B, G, 3)
    lever = np.sqrt(((centre[:, None, :, :] - anchor[:, :, None, :]) ** 2).sum(axis=3)) + ix.geom_rbound
    lever = np.where(ix.hinge[None, :, None], lever, 1.0)
    return np.einsum("bjg,bj->bg", ix.moves_speed * lever, active.astype(float))


def _step_times(d, ix, params, active, gap, gap_before, last_step, bracket) -> tuple[np.ndarray, np.ndarray]:
    """(B, F) closing time of each finger's next step (0 for a finger with no active joint),
    and (B, G) which geoms the step moves.

    A geom may move by its distance to the object (less half the tolerance) at its fastest
    point speed (conservative advancement); where the distance shrank over the last step, at
    the rate it shrank (secant), clipped to ``SECANT_CLIP`` conservative steps. A finger takes
    the smallest time of its geoms, at most ``max_step`` for its fastest joint, and at most half
    its bisection bracket.
    """
    tol, margin = params.tolerance, params.margin
    group_of_geom = np.maximum(ix.geom_group, 0)
    speed = _geom_speeds(d, ix, active)
    moving = speed > 0
    safe_time = np.maximum(gap - 0.5 * tol, 0.0) / np.where(moving, speed, 1.0)
    geom_last = last_step[:, group_of_geom]
    seen = (gap_before < margin) & (gap < margin) & (geom_last > 0)
    rate = np.where(seen, (gap_before - gap) / np.where(geom_last > 0, geom_last, 1.0), 0.0)
    secant = seen & (rate > 0)
    guess = np.where(secant, (gap - 0.5 * tol) / np.where(secant, rate, 1.0), safe_time)
    geom_time = np.where(moving, np.clip(guess, safe_time, SECANT_CLIP * safe_time), np.inf)
    finger_time = np.where(ix.geom_in_group[None], geom_time[:, :, None], np.inf).min(axis=1)  # (B, F)
    fastest = np.where(ix.joint_in_group[None], (active * ix.speed)[:, :, None], 0.0).max(axis=1)  # (B, F)
    t = np.minimum(finger_time, params.max_step / np.where(fastest > 0, fastest, 1.0))
    t = np.where(np.isfinite(bracket), np.minimum(t, 0.5 * bracket), t)
    return np.where(fastest > 0, t, 0.0), moving
