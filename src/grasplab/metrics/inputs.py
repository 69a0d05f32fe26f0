"""The arrays a metric needs, as frozen dataclasses checked on construction.

* :class:`GraspContacts` — a closed grasp: contacts, fingertips, palm frame, joints, spread.
* :class:`ObjectGeometry` — the grasped object: vertices (and faces), centre of mass,
  principal axes, plus derived quantities (hull, largest radius, interior samples).
* :class:`EnergySamples` — hand surface sample points with their nearest object points, the
  input of the GraspIt!-style contact energy.

Everything is in the object frame, SI units (metres, radians). The metrics layer knows nothing
of hands or simulators: the hand and simulator layers fill these from their own models.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasplab.errors import MetricsError
from grasplab.metrics._validate import float_array, int_array, rotation, unit_rows
from grasplab.metrics.solid import interior_grid, mesh_volume
from grasplab.util import check_count, check_real, frozen

__all__ = ["GraspContacts", "ObjectGeometry", "EnergySamples"]

#: Finger index of a contact on the palm or any link that belongs to no finger.
PALM = -1


def _set(obj: object, name: str, value: object) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class GraspContacts:
    """One closed grasp, described by arrays in the object frame.

    Attributes:
        points: (n, 3) float, metres: contact points on the object surface (n may be 0).
        normals: (n, 3) float: contact normals pointing INTO the object (stored unit length).
        finger: (n,) int: finger index of each contact in [0, f), or -1 (``PALM``) for the palm
            or any link of no finger.
        fingertips: (f, 3) float, metres: fingertip positions (the distal link's tip centre).
        palm_position: (3,) float, metres: centre of the palm face (the hand frame's origin).
        palm_frame: (3, 3) float rotation: the hand frame's orientation in the object frame
            (columns = hand x, y, z axes), as grasplab.hands defines the hand frame: origin at
            the palm-face centre, z = the approach direction out of the palm toward the fingers.
            For the BarrettHand y points from the two spreading fingers (F1, F2) toward the thumb
            (F3), the axis of thumb-finger opposition that skewness uses by default.
        joint_values: (j,) float, radians: finger joint angles (flexion; larger = more closed).
        joint_limits: (j, 2) float, radians: (open, closed) limit of each joint, open < closed.
        joint_finger: (j,) int: finger index of each joint in [0, f).
        spread: float radians, or None for a hand without a spread joint.
        spread_limits: (2,) float radians (min, max), given exactly when ``spread`` is.
    """

    points: np.ndarray
    normals: np.ndarray
    finger: np.ndarray
    fingertips: np.ndarray
    palm_position: np.ndarray
    palm_frame: np.ndarray
    joint_values: np.ndarray
    joint_limits: np.ndarray
    joint_finger: np.ndarray
    spread: float | None = None
    spread_limits: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        p = float_array("GraspContacts.points", self.points, (None, 3))
        n = p.shape[0]
        _set(self, "points", p)
        _set(self, "normals", unit_rows("GraspContacts.normals", float_array("GraspContacts.normals", self.normals, (n, 3))))
        tips = float_array("GraspContacts.fingertips", self.fingertips, (None, 3))
        f = tips.shape[0]
        if f < 1:
            raise MetricsError("GraspContacts.fingertips: a hand has at least one finger, got shape (0, 3)")
        _set(self, "fingertips", tips)
        _set(self, "finger", int_array("GraspContacts.finger", self.finger, n, PALM, f))
        _set(self, "palm_position", float_array("GraspContacts.palm_position", self.palm_position, (3,)))
        _set(self, "palm_frame", rotation("GraspContacts.palm_frame", self.palm_frame))
        q = float_array("GraspContacts.joint_values", self.joint_values, (None,))
        j = q.shape[0]
        _set(self, "joint_values", q)
        lim = float_array("GraspContacts.joint_limits", self.joint_limits, (j, 2))
        if j and not (lim[:, 1] > lim[:, 0]).all():
            i = int(np.argmin(lim[:, 1] - lim[:, 0]))
            raise MetricsError(f"GraspContacts.joint_limits: row {i} is {lim[i].tolist()}; need open < closed")
        _set(self, "joint_limits", lim)
        _set(self, "joint_finger", int_array("GraspContacts.joint_finger", self.joint_finger, j, 0, f))
        if (self.spread is None) != (self.spread_limits is None):
            raise MetricsError("GraspContacts: spread and spread_limits must be given together (or both None)")
        if self.spread is not None:
            _set(self, "spread", check_real(self.spread, "GraspContacts.spread", error=MetricsError))
            sl = float_array("GraspContacts.spread_limits", self.spread_limits, (2,))
            if not sl[1] > sl[0]:
                raise MetricsError(f"GraspContacts.spread_limits: need min < max, got {sl.tolist()}")
            _set(self, "spread_limits", (float(sl[0]), float(sl[1])))

    @property
    def n_contacts(self) -> int:
        """Number of contacts n."""
        return int(self.points.shape[0])

    @property
    def n_fingers(self) -> int:
        """Number of fingers f."""
        return int(self.fingertips.shape[0])

    def transformed(self, rotation_matrix: np.ndarray, translation: np.ndarray) -> "GraspContacts":
        """The same grasp after the rigid motion x -> R x + t of the whole scene.

        Args:
            rotation_matrix: (3, 3) rotation.
            translation: (3,) metres.
        """
        r = np.asarray(rotation_matrix, dtype=np.float64)
        t = np.asarray(translation, dtype=np.float64)
        return GraspContacts(
            self.points @ r.T + t,
            self.normals @ r.T,
            self.finger,
            self.fingertips @ r.T + t,
            r @ self.palm_position + t,
            r @ self.palm_frame,
            self.joint_values,
            self.joint_limits,
            self.joint_finger,
            self.spread,
            self.spread_limits,
        )


@dataclass(frozen=True)
class ObjectGeometry:
    """The grasped object, in its own frame.

    Construct it once per object; the derived attributes (hull, largest radius, interior
    samples) are computed here, not per grasp.

    Attributes:
        vertices: (v, 3) float, metres (v >= 1).
        center_of_mass: (3,) float, metres.
        principal_axes: (3, 3) float rotation; columns are the principal axes of inertia, column
            0 the object's principal axis (by grasplab's convention the axis of least moment of
            inertia, i.e. the long axis). Its sign is part of the object's description and fixes
            which end skewness measures from.
        faces: (t, 3) int triangle indices, or None for a point cloud.
        watertight: whether the mesh is one closed, consistently oriented body. When False (or
            faces is None) the volume-based metrics use the convex hull of the vertices instead
            and flag the result (``volume_fallback``).
        interior_points: (s, 3) float, metres: samples uniform over the object's volume, or None
            to build them here (a principal-frame grid, about ``n_interior`` points). Stored
            sorted by x.
        n_interior: target number of interior samples when building them.

    Derived attributes (set on construction):
        hull_vertices: (h, 3) float: vertices of the convex hull (all vertices if it is flat).
        max_radius: metres: largest distance of a vertex from the centre of mass (GraspIt!'s
            torque scale); 1.0 for a single point.
        extents: (3,) float, metres: the object's bounding extents (max - min) along the
            principal axes, in column order.
        volume: m^3 of the solid the interior samples fill (mesh or fallback hull).
        volume_fallback: True when the convex hull stands in for the mesh.
    """

    vertices: np.ndarray
    center_of_mass: np.ndarray
    principal_axes: np.ndarray
    faces: np.ndarray | None = None
    watertight: bool = True
    interior_points: np.ndarray | None = None
    n_interior: int = 2048
    hull_vertices: np.ndarray = field(init=False, repr=False)
    max_radius: float = field(init=False)
    extents: np.ndarray = field(init=False, repr=False)
    volume: float = field(init=False)
    volume_fallback: bool = field(init=False)

    def __post_init__(self) -> None:
        v = float_array("ObjectGeometry.vertices", self.vertices, (None, 3))
        if v.shape[0] < 1:
            raise MetricsError("ObjectGeometry.vertices: need at least one vertex")
        _set(self, "vertices", v)
        c = float_array("ObjectGeometry.center_of_mass", self.center_of_mass, (3,))
        _set(self, "center_of_mass", c)
        axes = rotation("ObjectGeometry.principal_axes", self.principal_axes)
        _set(self, "principal_axes", axes)
        if self.faces is not None:
            try:
                fa = np.asarray(self.faces).astype(np.int64)
            except (TypeError, ValueError):
                raise MetricsError("ObjectGeometry.faces: expected an integer array (t, 3)") from None
            if fa.ndim != 2 or fa.shape[1] != 3:
                raise MetricsError(f"ObjectGeometry.faces: expected shape (t, 3), got {fa.shape}")
            if fa.size and (fa.min() < 0 or fa.max() >= v.shape[0]):
                raise MetricsError(f"ObjectGeometry.faces: indices must lie in [0, {v.shape[0] - 1}]")
            _set(self, "faces", frozen(fa.copy()))
        check_count(self.n_interior, "ObjectGeometry.n_interior", 1, error=MetricsError)
        _set(self, "watertight", bool(self.watertight))
        fallback = (not self.watertight) or self.faces is None or len(self.faces) == 0
        _set(self, "volume_fallback", fallback)
        try:
            hv = v[ConvexHull(v).vertices]
        except (QhullError, ValueError):
            hv = v  # flat or tiny object: every vertex may be extreme
        _set(self, "hull_vertices", frozen(np.ascontiguousarray(hv)))
        r = float(np.sqrt(np.max(np.sum((hv - c) ** 2, axis=1))))
        _set(self, "max_radius", r if r > 0 else 1.0)
        along = (hv - c) @ axes
        _set(self, "extents", frozen(along.max(axis=0) - along.min(axis=0)))
        if self.interior_points is not None:
            ip = float_array("ObjectGeometry.interior_points", self.interior_points, (None, 3))
            samples = ip
            if not fallback:
                vol = mesh_volume(v, self.faces)
            else:
                try:
                    vol = float(ConvexHull(v).volume)
                except (QhullError, ValueError):
                    vol = 0.0
        else:
            samples, vol = interior_grid(v, self.faces, c, axes, int(self.n_interior), fallback)
        # sorted by x so that volume_enclosed can bisect to a region's slab
        _set(self, "interior_points", frozen(np.ascontiguousarray(samples[np.argsort(samples[:, 0], kind="stable")])))
        _set(self, "volume", float(vol))

    def transformed(self, rotation_matrix: np.ndarray, translation: np.ndarray) -> "ObjectGeometry":
        """The same object after the rigid motion x -> R x + t (interior samples moved along)."""
        r = np.asarray(rotation_matrix, dtype=np.float64)
        t = np.asarray(translation, dtype=np.float64)
        return ObjectGeometry(
            self.vertices @ r.T + t,
            r @ self.center_of_mass + t,
            r @ self.principal_axes,
            self.faces,
            self.watertight,
            self.interior_points @ r.T + t,
            self.n_interior,
        )


@dataclass(frozen=True)
class EnergySamples:
    """Hand surface samples and their nearest object points (the contact-energy input).

    The hand layer samples points on the links' inner surfaces (GraspIt!'s "virtual contacts");
    a distance query against the object (geometry or simulator layer) gives each sample's
    nearest object surface point.

    Attributes:
        points: (k, 3) float, metres: sample points on the hand surface (k >= 1).
        normals: (k, 3) float: hand surface normals there, pointing out of the hand (toward
            where the object should be), stored unit length.
        closest: (k, 3) float, metres: nearest object surface point of each sample.
        object_normals: (k, 3) float or None: outward object normals at ``closest``; used for the
            direction of a sample that touches the object (distance 0), where the sample-to-
            object direction is undefined.
    """

    points: np.ndarray
    normals: np.ndarray
    closest: np.ndarray
    object_normals: np.ndarray | None = None

    def __post_init__(self) -> None:
        p = float_array("EnergySamples.points", self.points, (None, 3))
        k = p.shape[0]
        if k < 1:
            raise MetricsError("EnergySamples.points: need at least one sample point")
        _set(self, "points", p)
        _set(self, "normals", unit_rows("EnergySamples.normals", float_array("EnergySamples.normals", self.normals, (k, 3))))
        _set(self, "closest", float_array("EnergySamples.closest", self.closest, (k, 3)))
        if self.object_normals is not None:
            on = float_array("EnergySamples.object_normals", self.object_normals, (k, 3))
            _set(self, "object_normals", unit_rows("EnergySamples.object_normals", on))
