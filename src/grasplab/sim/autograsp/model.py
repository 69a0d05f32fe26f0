"""The autograsp model: ``batch`` copies of the hand, the object's convex pieces and the table.

Everything is in the object frame. The hand copies are the simulator's own
``Hand.build_spec`` (so link shapes and joint limits agree with the simulator), attached to
mocap bodies with the prefixes ``h0/``, ``h1/``, ...; their collision geoms collide with the
object and the table but never with each other, and carry a distance margin so that
``mj_collision`` reports the pairs within it. Idle copies wait at :func:`park_position`.
"""

from __future__ import annotations

import mujoco
import numpy as np

from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.geometry.transforms import invert
from grasplab.hands import Hand
from grasplab.sim.autograsp.result import AutograspParams

__all__ = ["PARK", "build_model", "copy_prefix", "park_position"]

PARK = 1.0e3
"""[m] how far out idle hand copies wait, far outside every object's bounding box."""

# collision bits: the object and the table are type 1 / affinity 2, hand geoms type 2 /
# affinity 1, so hands meet the object and the table and never each other
HAND_CONTYPE, HAND_CONAFFINITY = 2, 1


def copy_prefix(b: int) -> str:
    """Name prefix of hand copy ``b`` in the model."""
    return f"h{b}/"


def park_position(b: int) -> list[float]:
    """(3,) [m] where hand copy ``b`` waits while it has no grasp (copies apart from each other)."""
    return [PARK * (b + 1), 0.0, PARK]


def build_model(hand: Hand, obj: ObjectModel, params: AutograspParams, batch: int) -> mujoco.MjModel:
    """Compile the autograsp model of ``batch`` hand copies on ``obj``.

    Geoms: ``table`` (the plane z = 0 of the world, seen from the object frame; a collider
    only if ``params.table``), ``object_part<k>`` (the object's convex pieces), and each hand
    copy's collision geoms (margin ``params.margin``) under ``h<b>/``. Bodies
    ``hand_base<b>``: the mocap body each copy hangs from. Gravity is off.

    Raises:
        SimError: the model does not compile.
    """
    spec = mujoco.MjSpec()
    spec.modelname = f"autograsp_{hand.name}_{obj.name}"
    spec.compiler.degree = False
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
    world = spec.worldbody
    # the table (world z = 0) seen from the object frame: the inverse of the object's rest pose
    tpos, tquat = invert(np.asarray(obj.rest_pos, float), np.asarray(obj.rest_quat, float))
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2.0, 2.0, 0.01], pos=tpos.tolist(),
                   quat=tquat.tolist(), contype=1 if params.table else 0, conaffinity=2 if params.table else 0)
    for k, part in enumerate(obj.parts):
        spec.add_mesh(name=f"part{k}", uservert=np.asarray(part, dtype=float).ravel().tolist())
        world.add_geom(name=f"object_part{k}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"part{k}",
                       contype=1, conaffinity=2)
    for b in range(batch):
        base = world.add_body(name=f"hand_base{b}", mocap=True, pos=park_position(b))
        hspec = hand.build_spec()
        for g in hspec.geoms:
            if g.contype == 0 and g.conaffinity == 0:
                continue  # visual only, as in the simulator
            g.contype, g.conaffinity = HAND_CONTYPE, HAND_CONAFFINITY
            g.margin = params.margin
            g.gap = 0.0
        spec.attach(hspec, frame=base.add_frame(), prefix=copy_prefix(b))
    try:
        return spec.compile()
    except Exception as exc:
        raise SimError(f"autograsp model for hand {hand.name!r} and object {obj.name!r} does not compile: {exc}") from None
