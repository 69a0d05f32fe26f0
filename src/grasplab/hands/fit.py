"""Whether an object's size suits a hand: too large to fit between its open fingers, or too thin
for its fingers to be stopped by it in the simulator.

Both limits come from the hand's own model, so built-in and user hands are judged alike:

* the *opening* is the widest gap between two fingertip links (each finger's last body) with
  every closing joint open, over the spread range (MuJoCo's ``mj_geomDistance``). An object whose every convex
  piece is thicker than the opening in every direction cannot be held across any part of it.
* the *tip step* is how far a finger moves in one physics step at its closing speeds: for each
  finger geom, the sum over the closing joints that carry it of the joint's speed times its
  lever to the geom's farthest point (a hinge) or the joint's speed (a slide), the largest over
  geoms; a bound, reached when the levers line up (a straight open finger). A contact is
  found only after the finger has entered the object, by up to one step; a piece thinner than
  two steps can be entered past its middle, and the contact then pushes the wrong way or lets
  the finger through. The minimum thickness is two tip steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from grasplab.geometry import ObjectModel
from grasplab.geometry.check import thinnest_width
from grasplab.geometry.transforms import quat_rotate
from grasplab.hands.base import Hand

__all__ = ["HandSize", "ObjectFit", "hand_size", "object_fit", "FIT_VERDICTS"]

FIT_VERDICTS = ("fits", "too thin", "too large")
_SPREADS = 19  # spread angles tried across the hand's range


@dataclass(frozen=True)
class HandSize:
    """The sizes of object a hand can hold.

    Attributes:
        opening: widest gap between two fingers, hand open [m].
        tip_step: finger travel in one physics step at closing speed [m].
        timestep: the physics step it is measured for [s].
    """

    opening: float
    tip_step: float
    timestep: float

    @property
    def min_thickness(self) -> float:
        """Thinnest piece the fingers are reliably stopped by: two tip steps [m]."""
        return 2.0 * self.tip_step


@dataclass(frozen=True)
class ObjectFit:
    """An object against a hand's sizes.

    Attributes:
        verdict: "fits", "too thin" or "too large".
        thinnest: the object's smallest caliper width [m].
        thinnest_part: the thinnest convex collision piece's smallest width [m].
        height: the object's height resting on the table [m].
        hand: the hand's sizes.
        message: one line saying what was found and what it means.
    """

    verdict: str
    thinnest: float
    thinnest_part: float
    height: float
    hand: HandSize
    message: str


def _fingertip_geoms(model: mujoco.MjModel, hand: Hand) -> list[list[int]]:
    """Collision geom ids of each finger's last link (the one that meets the object first;
    knuckles near the palm never open)."""
    out = []
    for _finger, bodies in hand.fingers:
        tip = model.body(bodies[-1]).id
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == tip
                 and (model.geom_contype[g] != 0 or model.geom_conaffinity[g] != 0)]
        if geoms:
            out.append(geoms)
    return out


def _opening(kin, hand: Hand) -> float:
    """Widest least distance between two fingertip links over the spread range [m] (0 for a
    one-finger hand)."""
    model, data = kin.model, kin.data
    fingers = _fingertip_geoms(model, hand)
    lo, hi = hand.spread_range
    best = 0.0
    for spread in np.linspace(lo, hi, _SPREADS) if hi > lo else [lo]:
        kin.forward(hand.joint_values(float(spread)))
        for a in range(len(fingers)):
            for b in range(a + 1, len(fingers)):
                gap = min(mujoco.mj_geomDistance(model, data, ga, gb, 1.0, None)
                          for ga in fingers[a] for gb in fingers[b])
                best = max(best, gap)
    return float(best)


def _tip_step(kin, hand: Hand, timestep: float) -> float:
    """Farthest a finger geom moves in ``timestep`` with every closing joint at its speed, open
    hand [m]: per geom, the speeds of the joints that carry it times their levers, summed."""
    model, data = kin.model, kin.data
    kin.forward(hand.joint_values(0.0))
    step = np.zeros(model.ngeom)
    for c in hand.closing:
        j = model.joint(c.joint).id
        carried = [g for g in range(model.ngeom) if _carries(model, model.jnt_bodyid[j], model.geom_bodyid[g])]
        for g in carried:
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE:
                step[g] += c.speed * timestep
            else:
                lever = float(np.linalg.norm(data.geom_xpos[g] - data.xanchor[j]) + model.geom_rbound[g])
                step[g] += c.speed * timestep * lever
    return float(step.max()) if model.ngeom else 0.0


def _carries(model: mujoco.MjModel, joint_body: int, body: int) -> bool:
    """Whether ``body`` is ``joint_body`` or hangs from it (moves with the joint)."""
    while body > joint_body:
        body = model.body_parentid[body]
    return body == joint_body


def hand_size(hand: Hand, timestep: float = 0.003) -> HandSize:
    """The hand's opening and tip step (see the module docstring).

    Args:
        hand: the hand.
        timestep: the simulator's physics step [s] (the default is ``SceneParams``'s 3 ms; the simulator's callers pass theirs).
    """
    kin = hand.kinematics()
    return HandSize(_opening(kin, hand), _tip_step(kin, hand, timestep), float(timestep))


def object_fit(obj: ObjectModel, hand: Hand, timestep: float = 0.003) -> ObjectFit:
    """Whether ``obj`` is too thin or too large for ``hand`` (see the module docstring).

    Too thin: the object's smallest width is under the hand's minimum thickness. Too large:
    every collision piece is thicker than the hand's opening in every direction. Otherwise it
    fits (some part of it can be held across).
    """
    size = hand_size(hand, timestep)
    thinnest = thinnest_width(np.asarray(obj.vertices))[0]
    thinnest_part = min(thinnest_width(np.asarray(p))[0] for p in obj.parts)
    z = quat_rotate(np.asarray(obj.rest_quat, float), np.asarray(obj.vertices, float))[:, 2]
    height = float(z.max() - z.min())
    mm = lambda x: f"{1000 * x:.1f} mm"  # noqa: E731
    if thinnest < size.min_thickness:
        verdict = "too thin"
        message = (f"{obj.name}: too thin for the {hand.name} hand: {mm(thinnest)} at its thinnest, under the "
                   f"{mm(size.min_thickness)} a finger travels in two {1000 * timestep:g} ms steps, so the fingers can "
                   f"pass into it before a contact stops them (wrong units? the mesh is read in the given --units)")
    elif thinnest_part > size.opening:
        verdict = "too large"
        message = (f"{obj.name}: too large for the {hand.name} hand: its thinnest part is {mm(thinnest_part)} across, "
                   f"wider than the hand's {mm(size.opening)} opening, so no part fits between the fingers "
                   f"(wrong units? the mesh is read in the given --units)")
    else:
        verdict = "fits"
        part = "" if thinnest <= size.opening else f"; the whole is wider, its thinnest piece is {mm(thinnest_part)}"
        message = (f"{obj.name}: fits the {hand.name} hand: {mm(thinnest)} at its thinnest{part} (opening "
                   f"{mm(size.opening)}, minimum thickness {mm(size.min_thickness)})")
    return ObjectFit(verdict, thinnest, thinnest_part, height, size, message)
