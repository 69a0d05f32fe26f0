"""The nine everyday objects of the seed study (Goins et al. 2016, Fig. 2), built procedurally.

Dimensions and masses, with their sources and assumptions, are in ``docs/objects.md``. Every
object frame has its origin at the centre of the resting face, z up, so the nominal pose on the
table is the identity. The surfaces are watertight; the collision pieces are the exact convex
pieces the objects are composed of.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from grasplab.errors import GeometryError
from grasplab.geometry.model import ObjectModel, mass_properties
from grasplab.geometry.planar_objects import PLANAR_OBJECTS, planar_object
from grasplab.geometry.shapes import Solid, bar, box, revolve, union

__all__ = ["BUILTIN_OBJECTS", "builtin_object", "list_objects", "object_names"]


@dataclass(frozen=True)
class _Spec:
    build: Callable[[], Solid]
    mass: float
    friction: float
    description: str


def _pitcher() -> Solid:
    body = revolve([(0.056, 0.0), (0.062, 0.03), (0.062, 0.228), (0.060, 0.254)])
    # handle and spout as measured on PitcherAssm.STL (docs/objects.md, "The pitcher's handle"):
    # a grip of 9 x 26 mm section 34 mm out from the body (the CAD's gap is 31-37 mm), from
    # 111 to 213 mm up, on two arms; a 19 x 16 mm spout at the rim opposite. Corners overlap a
    # few millimetres (the mass error is < 1 %).
    upper = bar((0.058, 0.0, 0.2085), (0.1045, 0.0, 0.2085), 0.026, 0.009, normal=(0, 0, 1))
    lower = bar((0.058, 0.0, 0.1155), (0.1045, 0.0, 0.1155), 0.026, 0.009, normal=(0, 0, 1))
    grip = bar((0.100, 0.0, 0.111), (0.100, 0.0, 0.213), 0.026, 0.009, normal=(1, 0, 0))
    spout = bar((-0.058, 0.0, 0.226), (-0.085, 0.0, 0.226), 0.019, 0.016, normal=(0, 0, 1))
    return union(body, upper, lower, grip, spout)


def _water_bottle() -> Solid:
    return revolve(
        [(0.030, 0.0), (0.0325, 0.005), (0.0325, 0.140), (0.026, 0.170), (0.014, 0.190), (0.014, 0.210)]
    )


def _cracker_box() -> Solid:
    return box((0.158, 0.060, 0.210), (0.0, 0.0, 0.105))


def _soap_dispenser() -> Solid:
    body = revolve([(0.033, 0.0), (0.035, 0.010), (0.035, 0.130), (0.020, 0.145), (0.012, 0.150), (0.012, 0.175)])
    head = box((0.050, 0.018, 0.015), (0.012, 0.0, 0.1825))
    return union(body, head)


def _martini_glass() -> Solid:
    base = revolve([(0.040, 0.0), (0.040, 0.006)])
    stem = revolve([(0.0045, 0.005), (0.0045, 0.095)])
    bowl = revolve([(0.006, 0.090), (0.0603, 0.165)])
    return union(base, stem, bowl)


def _wire_spool() -> Solid:
    lower = revolve([(0.050, 0.0), (0.050, 0.006)])
    core = revolve([(0.035, 0.005), (0.035, 0.055)])
    upper = revolve([(0.050, 0.054), (0.050, 0.060)])
    return union(lower, core, upper)


def _remote_control() -> Solid:
    return box((0.190, 0.050, 0.022), (0.0, 0.0, 0.011))


def _soda_can() -> Solid:
    return revolve([(0.026, 0.0), (0.033, 0.010), (0.033, 0.110), (0.027, 0.1223)])


def _cd_case() -> Solid:
    return box((0.142, 0.125, 0.0104), (0.0, 0.0, 0.0052))


_SPECS: dict[str, _Spec] = {
    "pitcher": _Spec(_pitcher, 0.34, 0.4, "plastic pitcher, 124 mm body, D handle, spout, 254 mm tall, empty"),
    "water_bottle": _Spec(_water_bottle, 0.52, 0.4, "0.5 l PET water bottle, full"),
    "cracker_box": _Spec(_cracker_box, 0.15, 0.5, "cracker box 158 x 60 x 210 mm, foam-filled"),
    "soap_dispenser": _Spec(_soap_dispenser, 0.30, 0.4, "pump soap dispenser, 250 ml, pump head"),
    "martini_glass": _Spec(_martini_glass, 0.17, 0.3, "martini glass, 120 mm cone bowl, 165 mm tall"),
    "wire_spool": _Spec(_wire_spool, 0.45, 0.4, "wire spool, 100 mm flanges, 60 mm wide, on a flange"),
    "remote_control": _Spec(_remote_control, 0.13, 0.5, "TV remote control 190 x 50 x 22 mm"),
    "soda_can": _Spec(_soda_can, 0.03, 0.35, "355 ml aluminium can, empty with a foam spacer"),
    "cd_case": _Spec(_cd_case, 0.09, 0.4, "CD jewel case 142 x 125 x 10.4 mm with disc, lying flat"),
}

BUILTIN_OBJECTS: tuple[str, ...] = tuple(_SPECS)
"""Names of the built-in objects, in the order of Goins et al. Fig. 2."""

_CACHE: dict[str, ObjectModel] = {}


def object_names() -> tuple[str, ...]:
    """Names of the built-in objects."""
    return BUILTIN_OBJECTS


def builtin_object(name: str) -> ObjectModel:
    """One of the nine built-in objects, or of the eight planar objects (``PLANAR_OBJECTS``).

    Args:
        name: one of :data:`BUILTIN_OBJECTS` or ``PLANAR_OBJECTS`` (``-`` and spaces are read as ``_``).

    Raises:
        GeometryError: unknown name; the message lists the valid ones.
    """
    key = str(name).strip().lower().replace("-", "_").replace(" ", "_")
    if key in PLANAR_OBJECTS:  # the Morales study's extruded objects (geometry/planar_objects.py)
        return planar_object(key)
    if key not in _SPECS:
        raise GeometryError(f"unknown object {name!r}; built-in objects are: {', '.join(BUILTIN_OBJECTS)}; "
                            f"planar objects: {', '.join(PLANAR_OBJECTS)}")
    if key not in _CACHE:
        spec = _SPECS[key]
        solid = spec.build()
        com, inertia, _ = mass_properties(solid.mesh, spec.mass)
        _CACHE[key] = ObjectModel(
            name=key,
            vertices=np.asarray(solid.mesh.vertices),
            faces=np.asarray(solid.mesh.faces),
            parts=solid.parts,
            mass=spec.mass,
            com=com,
            inertia=inertia,
            friction=spec.friction,
            n_bodies=int(solid.mesh.body_count),
            source="builtin",
            description=spec.description,
        )
    return _CACHE[key]


def list_objects() -> list[dict]:
    """Info rows (name, size [m], mass [kg], friction, bodies, parts, description) for every
    built-in object, for ``grasplab objects``."""
    return [builtin_object(n).info() for n in BUILTIN_OBJECTS]

