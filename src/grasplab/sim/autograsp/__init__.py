"""Kinematic closing for the metrics: GraspIt!'s autoGrasp on grasplab's MuJoCo hand models.

From the preshape at the grasp pose, every closing joint of every finger turns at its closing
speed (so coupled joints keep their ratio, e.g. the BarrettHand's distal = 0.344 x proximal)
while a joint stops as soon as any link it moves touches the object (or the table) within
``tolerance`` (0.1 mm), or reaches its upper limit. As on the BarrettHand's breakaway clutch, a
proximal link that touches stops its proximal joint while the distal joint closes on; a distal
link that touches stops the whole finger. Fingers close independently of each other. Nothing
is dynamic: no gravity, no forces, the object does not move.

Each step is sized by the distances MuJoCo reports (``mj_collision`` with a distance margin on
the hand geoms: exact GJK distances of separated convex pairs, EPA depths of overlapping ones):
a step moves no point of a link farther than the link's distance to the object (conservative
advancement, with a secant guess near contact), and a step that still overshoots by more than
the tolerance is taken back and halved (bisection) until the link lands within the tolerance.

The model holds the hand (the simulator's own ``Hand.build_spec``, so link shapes and joint
limits agree with the simulator), the object's convex collision pieces at the origin of the
object frame and the table plane where the object's rest pose puts it. It is compiled once per
(hand, object) in :class:`AutoGrasper` and its ``MjData`` is reused for every grasp.

Units, one module each: ``result`` (settings and the result record), ``model`` (building the
MuJoCo model), ``index`` (its joint and geom ids, a frozen :class:`HandIndex`), ``closing``
(the stepping loop), ``contacts`` (distances and contact extraction), ``surface`` (the
hand-surface samples) and ``grasper`` (:class:`AutoGrasper`, which composes them).

Frames and units: everything in the object frame, metres, radians; quaternions w-x-y-z.
"""

from grasplab.sim.autograsp.grasper import AutoGrasper, autograsp
from grasplab.sim.autograsp.index import HandIndex
from grasplab.sim.autograsp.result import PALM_FINGER, AutograspParams, AutograspResult

__all__ = ["AutograspParams", "AutograspResult", "AutoGrasper", "HandIndex", "autograsp", "PALM_FINGER"]
