"""Convex decomposition of concave meshes for collision.

MuJoCo collides every mesh geom as its convex hull, so a concave object (a pitcher's handle
loop, a glass's bowl, a mug's handle) needs several convex pieces. Two methods, always chosen
by name, never by what happens to be installed:

* ``"coacd"`` (the default): CoACD (Wei et al., SIGGRAPH 2022). Its collision-aware concavity
  metric keeps holes and handles that V-HACD's voxel metric tends to fill, it ships wheels on
  PyPI, and it is deterministic for a fixed seed. It is part of ``grasplab[sim]``; asking for
  it without the package installed is an error that names the extra, not a quiet switch to
  hulls, so that the same call gives the same collision geometry on every machine.
* ``"hull"``: one convex hull per connected body (what MuJoCo alone would do), in
  milliseconds; for quick runs on large CAD meshes where the concavities do not matter.

CoACD results are cached on disk by mesh content and settings, because CoACD takes seconds per
body.
"""

from __future__ import annotations

import hashlib
import importlib
import os
from pathlib import Path

import numpy as np
import trimesh

from grasplab.errors import GeometryError
from grasplab.util import atomic_write

__all__ = ["convex_decomposition", "DECOMPOSITION_METHODS", "DEFAULT_DECOMPOSITION", "cache_dir"]

DECOMPOSITION_METHODS = ("coacd", "hull")
DEFAULT_DECOMPOSITION = "coacd"
# The package each method needs and the extra that installs it.
_NEEDS = {"coacd": ("coacd", "sim")}


def cache_dir() -> Path:
    """Folder for cached decompositions: ``$GRASPLAB_CACHE`` or ``~/.cache/grasplab``."""
    return Path(os.environ.get("GRASPLAB_CACHE", Path.home() / ".cache" / "grasplab")) / "convex"


def _check_available(method: str) -> None:
    """Raise if ``method`` needs a package that is not installed, naming the extra."""
    if method not in _NEEDS:
        return
    package, extra = _NEEDS[method]
    try:
        importlib.import_module(package)
    except ImportError:
        raise GeometryError(
            f"decomposition {method!r} needs the {package} package, which is not installed: "
            f"pip install 'grasplab[{extra}]' (or pass decomposition='hull' for one convex hull per body)"
        ) from None


def convex_decomposition(
    mesh: trimesh.Trimesh,
    method: str = DEFAULT_DECOMPOSITION,
    threshold: float = 0.08,
    max_parts: int = 12,
    max_part_vertices: int = 64,
    cache: bool = True,
) -> tuple[list[np.ndarray], list[str]]:
    """Split a mesh into convex pieces, body by body.

    Args:
        mesh: closed surface [m]; several bodies are decomposed one by one.
        method: "coacd" (default) or "hull", see the module docstring.
        threshold: CoACD concavity threshold (0.01 fine ... 1 coarse), relative to the body size.
        max_parts: most pieces per body.
        max_part_vertices: most hull vertices per piece (fewer vertices collide faster).
        cache: reuse an earlier result for the same mesh and settings.

    Returns:
        (parts, notes): vertex arrays (k, 3) [m], and notes for the object's record (none
        today; kept so that a method can report what it approximated).

    Raises:
        GeometryError: unknown method, or one whose package is not installed (the message
            names the extra to install).
    """
    if method not in DECOMPOSITION_METHODS:
        raise GeometryError(f"unknown decomposition {method!r}; valid: {', '.join(DECOMPOSITION_METHODS)}")
    _check_available(method)
    notes: list[str] = []
    bodies = mesh.split(only_watertight=False) if mesh.body_count > 1 else [mesh]
    parts: list[np.ndarray] = []
    for body in bodies:
        if method == "hull" or body.is_convex:
            parts.append(np.asarray(body.convex_hull.vertices))
        else:
            parts.extend(_coacd(body, threshold, max_parts, max_part_vertices, cache))
    return parts, notes


def _coacd(body, threshold, max_parts, max_part_vertices, cache) -> list[np.ndarray]:
    key = hashlib.sha256()
    key.update(np.ascontiguousarray(body.vertices, dtype=np.float64).tobytes())
    key.update(np.ascontiguousarray(body.faces, dtype=np.int64).tobytes())
    key.update(f"{threshold}|{max_parts}|{max_part_vertices}|v1".encode())
    path = cache_dir() / f"{key.hexdigest()[:32]}.npz"
    if cache and path.exists():
        with np.load(path) as z:
            return [z[k] for k in sorted(z.files, key=lambda s: int(s[1:]))]
    import coacd  # optional (grasplab[sim]); checked by _check_available before we get here

    coacd.set_log_level("error")
    result = coacd.run_coacd(
        coacd.Mesh(np.asarray(body.vertices, dtype=np.float64), np.asarray(body.faces, dtype=np.int32)),
        threshold=threshold,
        max_convex_hull=max_parts,
        preprocess_mode="off",
        resolution=1000,
        mcts_iterations=60,
        mcts_max_depth=2,
        mcts_nodes=12,
        max_ch_vertex=max_part_vertices,
        seed=0,
    )
    parts = [np.asarray(v, dtype=float) for v, _f in result if len(v) >= 4]
    if not parts:
        parts = [np.asarray(body.convex_hull.vertices)]
    if cache:
        atomic_write(path, lambda tmp: np.savez(tmp, **{f"p{i}": p for i, p in enumerate(parts)}))
    return parts
