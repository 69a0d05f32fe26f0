"""Atomic file writes: a killed run leaves the previous file or none, never half of one."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path


def atomic_write(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Call ``write(tmp)`` on a hidden sibling of ``path``, then rename it onto ``path``.

    The rename is atomic on one file system, so readers see the old file or the new one. The
    temporary name keeps the suffix, for writers that choose the format by it.

    Args:
        path: the file to create or replace; its folder is created if needed.
        write: writes the whole file to the path it is given.

    Returns:
        ``path`` as a :class:`~pathlib.Path`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".partial-{path.name}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def write_json(path: str | Path, data: object) -> Path:
    """Write ``data`` as indented JSON (keys in given order), atomically."""
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    return atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
