"""grasplab.geometry: meshes, the nine built-in objects, mass properties, principal axes.

Imports numpy, scipy and trimesh; CoACD (part of grasplab[sim]) when a mesh is decomposed with it.
"""

from pathlib import Path

from grasplab.errors import GeometryError
from grasplab.geometry.decompose import DECOMPOSITION_METHODS, DEFAULT_DECOMPOSITION, convex_decomposition
from grasplab.geometry.meshfile import MESH_SUFFIXES, UNITS, UP_AXES, load_mesh, load_object
from grasplab.geometry.model import GeometryWarning, ObjectModel, mass_properties
from grasplab.geometry.objects import BUILTIN_OBJECTS, builtin_object, list_objects, object_names

__all__ = [
    "BUILTIN_OBJECTS",
    "DECOMPOSITION_METHODS",
    "DEFAULT_DECOMPOSITION",
    "MESH_SUFFIXES",
    "UNITS",
    "UP_AXES",
    "GeometryWarning",
    "ObjectModel",
    "builtin_object",
    "convex_decomposition",
    "get_object",
    "list_objects",
    "load_mesh",
    "load_object",
    "mass_properties",
    "object_names",
]


def get_object(name_or_path, **kwargs) -> ObjectModel:
    """A built-in object by name, or a user mesh by path (``kwargs`` go to :func:`load_object`).

    Raises:
        GeometryError: neither a built-in name nor a readable mesh file; lists the valid names.
    """
    s = str(name_or_path)
    if Path(s).suffix.lower() in MESH_SUFFIXES or Path(s).is_file():
        return load_object(s, **kwargs)
    if kwargs:
        raise GeometryError(f"options {sorted(kwargs)} apply only to mesh files, not built-in {s!r}")
    return builtin_object(s)
