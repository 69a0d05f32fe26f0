"""``grasplab objects --check``: each object checked before simulation.

Two things decide whether the simulator grasps what the mesh shows: how far MuJoCo's convex
collision pieces are from the mesh (:func:`~grasplab.geometry.check.decomposition_error`), and
whether the object's size suits the hand (:func:`~grasplab.hands.fit.object_fit`). One table
row per object, then one line per finding, so that a bad decomposition or wrong units are seen
before hours of trials.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import trimesh

from grasplab.cli.display import out_console, print_notices, print_table
from grasplab.geometry import BUILTIN_OBJECTS, MESH_SUFFIXES, ObjectModel, get_object
from grasplab.geometry.check import DecompositionError, decomposition_error, decomposition_findings
from grasplab.hands import Hand
from grasplab.hands.fit import ObjectFit, object_fit
from grasplab.sim import SceneParams

__all__ = ["ObjectCheck", "check_objects", "print_checks"]


@dataclass(frozen=True)
class ObjectCheck:
    """One object's check: its collision pieces against its mesh (``findings``: one line per
    thing off), its size against the hand."""

    obj: ObjectModel
    error: DecompositionError
    fit: ObjectFit
    findings: tuple[str, ...]

    @property
    def passed(self) -> bool:
        """Nothing off: the pieces match the mesh and the hand can hold it."""
        return self.fit.verdict == "fits" and not self.findings


def _load(name: str, mesh_options: dict) -> ObjectModel:
    """A built-in object, or a mesh file with the mesh options; the loader's notices are kept in
    the object's notes (printed as notices before the findings), not shown as Python warnings."""
    is_file = Path(name).suffix.lower() in MESH_SUFFIXES or Path(name).is_file()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return get_object(name, **(mesh_options if is_file else {}))


def check_objects(names, hand: Hand, mesh_options: dict, resolution: int, samples: int, seed: int,
                  decomposition: str) -> list[ObjectCheck]:
    """Check each object of ``names`` (every built-in object when empty) for ``hand``."""
    checks = []
    for name in names or BUILTIN_OBJECTS:
        obj = _load(name, {**mesh_options, "decomposition": decomposition})
        mesh = trimesh.Trimesh(obj.vertices, obj.faces, process=False)
        error = decomposition_error(mesh, obj.parts, resolution=resolution, samples=samples, seed=seed)
        found = decomposition_findings(obj.name, error)
        if found and obj.source != "builtin" and decomposition == "hull":
            found[-1] += " (one hull per body: try --decomposition coacd)"
        checks.append(ObjectCheck(obj, error, object_fit(obj, hand, SceneParams().timestep), tuple(found)))
    return checks


def _mm(x: float) -> str:
    return f"{1000 * x:.1f}"


def _share(value: float) -> str:
    return "-" if value != value else f"{100 * value:.0f} %"  # NaN: an open surface has no volume


def print_checks(checks: list[ObjectCheck], hand: Hand) -> None:
    """The table of checks, then each object's findings."""
    size = checks[0].fit.hand
    print_table(f"Objects against their collision pieces and the {hand.name} hand (opening {_mm(size.opening)} mm, "
                f"minimum thickness {_mm(size.min_thickness)} mm)",
                ("object", "pieces", "overfill", "missing", "mesh → pieces [mm] mean / max",
                 "pieces → mesh [mm] mean / max", "thinnest [mm]", "hand"), (
        (c.obj.name, str(c.error.n_parts), _share(c.error.overfill_fraction), _share(c.error.missing_fraction),
         f"{_mm(c.error.surface_to_collision_mean)} / {_mm(c.error.surface_to_collision_max)}",
         f"{_mm(c.error.collision_to_surface_mean)} / {_mm(c.error.collision_to_surface_max)}",
         _mm(c.fit.thinnest), c.fit.verdict) for c in checks))
    print_notices(note for c in checks for note in c.obj.notes)  # the loader's: up axis, mass, watertight
    for c in checks:
        for line in (*c.findings, c.fit.message):
            out_console.print(line, soft_wrap=True)
    bad = [c.obj.name for c in checks if not c.passed]
    out_console.print(f"{len(checks) - len(bad)} of {len(checks)} objects passed"
                      + (f"; look at {', '.join(bad)} before simulating" if bad else ""))
