"""What autograsp takes and gives: its settings and the record of one closed grasp."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from grasplab.errors import SimError
from grasplab.util import readonly

__all__ = ["AutograspParams", "AutograspResult", "PALM_FINGER"]

PALM_FINGER = -1
"""Finger index of a contact on the palm (or any hand link that belongs to no finger)."""


@dataclass(frozen=True)
class AutograspParams:
    """Settings of the kinematic closing.

    Attributes:
        tolerance: [m] a link touches when its distance to the object is at most this (0.1 mm).
        margin: [m] range of the distance queries; farther links move by steps of this size.
        max_step: [rad or m] largest step of the fastest joint of a finger per iteration.
        infeasible_depth: [m] a preshape whose hand penetrates the object or the table deeper
            than this is infeasible (the simulator's ``penetration_tolerance`` default, 1 mm,
            so both call the same poses infeasible).
        table: whether the table plane is an obstacle (fingers stop on it, as in the simulator).
        max_iterations: closing iterations before giving up (the result says not converged).
    """

    tolerance: float = 1e-4
    margin: float = 0.03
    max_step: float = 0.25
    infeasible_depth: float = 1e-3
    table: bool = True
    max_iterations: int = 300

    def __post_init__(self):
        for k in ("tolerance", "margin", "max_step", "infeasible_depth"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise SimError(f"AutograspParams.{k} must be > 0, got {v}")
        if self.margin <= 2 * self.tolerance:
            raise SimError("AutograspParams.margin must exceed twice the tolerance")
        if self.infeasible_depth < self.tolerance:
            raise SimError("AutograspParams.infeasible_depth must be >= tolerance")
        if isinstance(self.max_iterations, bool) or int(self.max_iterations) < 1:
            raise SimError(f"AutograspParams.max_iterations must be an integer >= 1, got {self.max_iterations!r}")


def _checked(name: str, value, shape: tuple, dtype=np.float64) -> np.ndarray:
    """A read-only array of ``value`` with ``shape`` (-1: any length), else a SimError."""
    a = readonly(value, dtype)
    if a.ndim != len(shape) or any(s not in (-1, n) for s, n in zip(shape, a.shape)):
        want = tuple("k" if s == -1 else s for s in shape)
        raise SimError(f"AutograspResult.{name}: expected shape {want}, got {a.shape}")
    return a


@dataclass(frozen=True)
class AutograspResult:
    """One grasp closed kinematically (object frame, metres, radians).

    Attributes:
        feasible: False when the preshape already penetrates the object or the table.
        reason: "" for a feasible grasp, else "infeasible: ..." saying which link and how deep.
        joint_names: the hand's closing joints, in ``hand.closing`` order.
        joint_values: (j,) final closing-joint values [rad or m].
        joint_limits: (j, 2) (open, closed) limits of the closing joints.
        joint_finger: (j,) finger index of each closing joint (``hand.fingers`` order).
        stalled: (j,) True where the joint stopped at a contact (else at its limit).
        spread: the grasp's spread angle [rad].
        points: (n, 3) contact points on the object surface.
        normals: (n, 3) unit contact normals pointing INTO the object.
        distances: (n,) signed link-object distance of each contact [m] (negative: overlap).
        links: n body names (hand model names, no prefix) of the touching links.
        finger: (n,) finger index of each contact, ``PALM_FINGER`` (-1) for the palm.
        fingertips: (f, 3) fingertip positions (the ``<finger>_tip`` site, else the finger's
            last body origin).
        palm_position: (3,) hand-frame origin (palm-face centre).
        palm_frame: (3, 3) hand-frame axes as columns.
        table_links: body names of links resting on the table plane at the end.
        iterations: closing iterations used.
        converged: every joint stopped at a contact or a limit within ``max_iterations``.
        sample_points: (k, 3) points on the inner surfaces of the palm and the finger links,
            or None when not requested (the contact-energy samples).
        sample_normals: (k, 3) unit outward hand normals there, or None.
    """

    feasible: bool
    reason: str
    joint_names: tuple
    joint_values: np.ndarray
    joint_limits: np.ndarray
    joint_finger: np.ndarray
    stalled: np.ndarray
    spread: float
    points: np.ndarray
    normals: np.ndarray
    distances: np.ndarray
    links: tuple
    finger: np.ndarray
    fingertips: np.ndarray
    palm_position: np.ndarray
    palm_frame: np.ndarray
    table_links: tuple = ()
    iterations: int = 0
    converged: bool = True
    sample_points: np.ndarray | None = None
    sample_normals: np.ndarray | None = None

    def __post_init__(self):
        j = len(self.joint_names)
        n = len(self.links)
        arrays = {
            "joint_values": ((j,), np.float64), "joint_limits": ((j, 2), np.float64), "points": ((n, 3), np.float64),
            "normals": ((n, 3), np.float64), "distances": ((n,), np.float64), "palm_position": ((3,), np.float64),
            "palm_frame": ((3, 3), np.float64), "joint_finger": ((j,), np.int64), "finger": ((n,), np.int64),
            "stalled": ((j,), bool), "fingertips": ((-1, 3), np.float64),
        }
        for k, (shape, dtype) in arrays.items():
            object.__setattr__(self, k, _checked(k, getattr(self, k), shape, dtype))
        if (self.sample_points is None) != (self.sample_normals is None):
            raise SimError("AutograspResult: sample_points and sample_normals go together")
        if self.sample_points is not None:
            sp, sn = readonly(self.sample_points), readonly(self.sample_normals)
            if sp.ndim != 2 or sp.shape[1] != 3 or sn.shape != sp.shape:
                raise SimError("AutograspResult: sample_points and sample_normals must both be (k, 3)")
            object.__setattr__(self, "sample_points", sp)
            object.__setattr__(self, "sample_normals", sn)
        object.__setattr__(self, "links", tuple(self.links))
        object.__setattr__(self, "table_links", tuple(self.table_links))

    @property
    def n_contacts(self) -> int:
        return len(self.links)

    @property
    def fingers_in_contact(self) -> np.ndarray:
        """Sorted finger indices (>= 0) with at least one contact."""
        return np.unique(self.finger[self.finger >= 0])

    def merged(self, radius: float = 0.002) -> "AutograspResult":
        """The same result with the contacts of one link that lie within ``radius`` [m] of each
        other merged into one (mean point on the object, normalised mean normal, smallest
        distance). A link touching two adjacent convex pieces of the object at their seam
        reports two nearly coincident contacts; merging them changes the wrench space by
        O(radius) and makes its hull much cheaper."""
        if self.n_contacts < 2 or radius <= 0:
            return self
        keep_p, keep_n, keep_d, keep_l, keep_f = [], [], [], [], []
        links = np.array(self.links, dtype=object)
        for link in dict.fromkeys(self.links):
            idx = np.flatnonzero(links == link)
            todo = list(idx)
            while todo:
                i = todo.pop(0)
                near = [k for k in todo if np.linalg.norm(self.points[k] - self.points[i]) <= radius]
                group = [i, *near]
                todo = [k for k in todo if k not in near]
                nn = self.normals[group].sum(axis=0)
                norm = np.linalg.norm(nn)
                keep_p.append(self.points[group].mean(axis=0))
                keep_n.append(nn / norm if norm > 1e-12 else self.normals[i])
                keep_d.append(self.distances[group].min())
                keep_l.append(link)
                keep_f.append(self.finger[i])
        return replace(self, points=np.array(keep_p).reshape(-1, 3), normals=np.array(keep_n).reshape(-1, 3),
                       distances=np.array(keep_d), links=tuple(keep_l), finger=np.array(keep_f, dtype=np.int64))
