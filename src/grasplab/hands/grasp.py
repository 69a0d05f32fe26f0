"""Grasps and grasp tables (CSV / Parquet); format in docs/protocols.md.

A grasp is the hand pose in the object frame (position [m], unit quaternion w-x-y-z), the
spread angle [rad] and optionally a preshape (values of the hand's preshape joints). A
quaternion whose norm is off by at most 10 % is normalised with a :class:`GraspNotice`
warning naming the grasp; a zero, non-finite or further-off one is an error (it is most
likely not a quaternion at all, e.g. Euler angles or a column shifted).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from grasplab.errors import HandError

__all__ = ["Grasp", "GraspNotice", "read_grasps", "write_grasps", "GRASP_COLUMNS", "QUAT_TOLERANCE"]

GRASP_COLUMNS = ("grasp_id", "object", "x", "y", "z", "qw", "qx", "qy", "qz", "spread", "preshape")
QUAT_TOLERANCE = 0.10
"""Largest relative deviation of |q| from 1 that is normalised (with a notice) instead of refused."""


class GraspNotice(UserWarning):
    """A grasp was accepted after a change (e.g. its quaternion normalised)."""


@dataclass(frozen=True, eq=False)
class Grasp:
    """One grasp.

    Attributes:
        id: identifier, unique within a table.
        object: object name (built-in name or mesh file stem).
        position: (3,) float, palm-face centre in the object frame [m].
        quaternion: (4,) float, hand orientation in the object frame, w-x-y-z, unit.
        spread: spread angle [rad] (0 for hands without spread).
        preshape: optional values of the hand's preshape joints [rad or m].
    """

    id: str
    object: str
    position: np.ndarray
    quaternion: np.ndarray
    spread: float = 0.0
    preshape: tuple | None = None

    def __post_init__(self):
        gid = str(self.id)
        if not gid:
            raise HandError("grasp id must be a non-empty string")
        p = np.asarray(self.position, dtype=float).reshape(-1)
        q = np.asarray(self.quaternion, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise HandError(f"grasp {gid!r}: position must be 3 finite numbers [m], got {p.tolist()}")
        if q.shape != (4,) or not np.all(np.isfinite(q)):
            raise HandError(f"grasp {gid!r}: quaternion must be 4 finite numbers (w, x, y, z), got {q.tolist()}")
        n = float(np.linalg.norm(q))
        if abs(n - 1.0) > QUAT_TOLERANCE:
            raise HandError(
                f"grasp {gid!r}: quaternion {q.tolist()} has norm {n:.4g}; expected a unit quaternion "
                f"(w, x, y, z); norms within {QUAT_TOLERANCE:.0%} of 1 are normalised"
            )
        if abs(n - 1.0) > 1e-9:
            if abs(n - 1.0) > 1e-6:
                warnings.warn(f"grasp {gid!r}: quaternion norm {n:.6g} normalised to 1", GraspNotice, stacklevel=3)
            q = q / n
        if q[0] < 0:
            q = -q  # same rotation; w >= 0 makes equal grasps compare equal
        spread = float(self.spread)
        if not np.isfinite(spread):
            raise HandError(f"grasp {gid!r}: spread must be finite [rad]")
        pre = None
        if self.preshape is not None:
            pre = tuple(float(v) for v in np.asarray(self.preshape, dtype=float).ravel())
            if not all(np.isfinite(pre)):
                raise HandError(f"grasp {gid!r}: preshape values must be finite")
        p.setflags(write=False)
        q.setflags(write=False)
        for k, v in (("id", gid), ("object", str(self.object)), ("position", p), ("quaternion", q),
                     ("spread", spread), ("preshape", pre)):
            object.__setattr__(self, k, v)

    def __eq__(self, other):
        return (
            isinstance(other, Grasp)
            and (self.id, self.object, self.spread, self.preshape) == (other.id, other.object, other.spread, other.preshape)
            and np.array_equal(self.position, other.position)
            and np.array_equal(self.quaternion, other.quaternion)
        )

    def __hash__(self):
        return hash((self.id, self.object, self.spread, self.preshape, self.position.tobytes(), self.quaternion.tobytes()))

    @classmethod
    def from_row(cls, row: Mapping, where: str = "", scale: float = 1.0) -> "Grasp":
        """A grasp from a table row: the inverse of :meth:`to_row`.

        Args:
            row: a mapping with the keys :data:`GRASP_COLUMNS` (``preshape`` optional: missing,
                None, NaN or "" is no preshape; else ``;``-separated numbers or a sequence).
            where: where the row comes from, for error messages (default: the grasp id).
            scale: [m per unit] factor of x, y, z (0.001 for a table in millimetres).

        Raises:
            HandError: a missing column or a bad value (the message starts with ``where``).
        """
        where = where or f"grasp {row.get('grasp_id')!r}"
        missing = [c for c in GRASP_COLUMNS[:-1] if c not in row]
        if missing:
            raise HandError(f"{where}: lacks columns {missing}; needs {list(GRASP_COLUMNS)}")
        try:
            vals = {c: float(row[c]) for c in ("x", "y", "z", "qw", "qx", "qy", "qz", "spread")}
        except (TypeError, ValueError) as exc:
            raise HandError(f"{where}: non-numeric value ({exc})") from None
        return cls(
            id=str(row["grasp_id"]), object=str(row["object"]),
            position=np.array([vals["x"], vals["y"], vals["z"]]) * scale,
            quaternion=np.array([vals["qw"], vals["qx"], vals["qy"], vals["qz"]]),
            spread=vals["spread"], preshape=_parse_preshape(row.get("preshape"), where),
        )

    def to_row(self) -> dict:
        """A table row (see :data:`GRASP_COLUMNS`); preshape as ``;``-separated text."""
        return {
            "grasp_id": self.id, "object": self.object,
            "x": float(self.position[0]), "y": float(self.position[1]), "z": float(self.position[2]),
            "qw": float(self.quaternion[0]), "qx": float(self.quaternion[1]),
            "qy": float(self.quaternion[2]), "qz": float(self.quaternion[3]),
            "spread": self.spread,
            "preshape": "" if self.preshape is None else ";".join(repr(v) for v in self.preshape),
        }


def _parse_preshape(val, where: str) -> tuple | None:
    """A preshape cell as numbers: None, NaN or "" is none; text is ``;``- or ``,``-separated."""
    if val is None:
        return None
    if isinstance(val, float) and np.isnan(val):
        return None
    if isinstance(val, (list, tuple, np.ndarray)):
        return tuple(float(v) for v in val)
    s = str(val).strip()
    if not s:
        return None
    try:
        return tuple(float(v) for v in s.replace(",", ";").split(";") if v.strip())
    except ValueError:
        raise HandError(f"{where}: preshape {s!r} is not ';'-separated numbers") from None


def read_grasps(path: str | Path, units: str = "m") -> list[Grasp]:
    """Read a grasp table (.csv or .parquet).

    Args:
        path: the table; columns :data:`GRASP_COLUMNS` (``preshape`` optional).
        units: length unit of x, y, z ("m", "cm", "mm"); angles are always radians.

    Raises:
        HandError: unreadable file, missing column, bad value (names file, row and column), or
            duplicate grasp ids.
    """
    import pandas as pd

    path = Path(path)
    scale = {"m": 1.0, "cm": 0.01, "mm": 0.001}.get(units)
    if scale is None:
        raise HandError(f"unknown units {units!r}; valid: m, cm, mm")
    try:
        if path.suffix.lower() == ".parquet":
            df = pd.read_parquet(path)
        elif path.suffix.lower() == ".csv":
            df = pd.read_csv(path, dtype={"grasp_id": str, "object": str, "preshape": str}, keep_default_na=False)
        else:
            raise HandError(f"grasp table {str(path)!r}: suffix must be .csv or .parquet")
    except HandError:
        raise
    except Exception as exc:
        raise HandError(f"cannot read grasp table {str(path)!r}: {exc}") from None
    missing = [c for c in GRASP_COLUMNS[:-1] if c not in df.columns]
    if missing:
        raise HandError(f"grasp table {str(path)!r} lacks columns {missing}; needs {list(GRASP_COLUMNS)}")
    grasps, seen = [], set()
    for i, row in enumerate(df.to_dict("records")):
        where = f"{path.name} row {i + 1} (grasp {row['grasp_id']!r})"
        g = Grasp.from_row(row, where, scale)
        if g.id in seen:
            raise HandError(f"{where}: duplicate grasp id {g.id!r}")
        seen.add(g.id)
        grasps.append(g)
    return grasps


def write_grasps(grasps, path: str | Path) -> Path:
    """Write grasps to .csv or .parquet (metres, radians). Returns the path."""
    import pandas as pd

    path = Path(path)
    df = pd.DataFrame([g.to_row() for g in grasps], columns=list(GRASP_COLUMNS))
    if path.suffix.lower() == ".parquet":
        df.to_parquet(path, index=False)
    elif path.suffix.lower() == ".csv":
        df.to_csv(path, index=False, float_format="%.17g")
    else:
        raise HandError(f"grasp table {str(path)!r}: suffix must be .csv or .parquet")
    return path
