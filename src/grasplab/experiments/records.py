"""Records every paper reproduction shares: :class:`Verdict`, and the JSON form of records.

A verdict is what a reproduction says about one claim of its paper: the claim in words, whether
it holds (True, False, or None where the run lacks the numbers the rule needs) and the evidence,
the numbers the rule compared. Its JSON form is ``{"claim", "holds", "evidence"}``, as in a run's
``summary.json`` and ``verdicts.csv``.

:class:`JsonRecord` gives a frozen dataclass of JSON values its ``to_dict`` / ``from_dict``:
keys in field order, and a field whose default is None left out while it is None, so a record
read from an older file (which lacks a field added since) writes back the same keys it was
read with.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, dataclass, fields
from typing import Any

from grasplab.errors import GraspLabError

__all__ = ["JsonRecord", "Verdict", "json_value"]


def json_value(value: Any) -> Any:
    """``value`` with every record, tuple and mapping in it turned into dicts and lists."""
    if isinstance(value, JsonRecord):
        return value.to_dict()
    if isinstance(value, Mapping):
        return {k: json_value(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_value(v) for v in value]
    return value


class JsonRecord:
    """Mixin of a frozen dataclass whose fields are JSON values or other records."""

    def to_dict(self) -> dict:
        """The record's JSON form: one key per field in field order; optional fields (default
        None) only where set."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.default is None:
                continue
            out[f.name] = json_value(value)
        return out

    @classmethod
    def _fields_of(cls, data: Mapping, what: str) -> dict:
        """The keyword arguments of ``cls`` in ``data`` (other keys are ignored).

        Raises:
            GraspLabError: a required field is missing (the message names it and ``what``).
        """
        if not isinstance(data, Mapping):
            raise GraspLabError(f"{what}: expected a JSON object for {cls.__name__}, got {type(data).__name__}")
        required = [f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING]
        missing = [k for k in required if k not in data]
        if missing:
            raise GraspLabError(f"{what}: {cls.__name__} needs {required}; missing {missing}")
        return {f.name: data[f.name] for f in fields(cls) if f.name in data}

    @classmethod
    def from_dict(cls, data: Mapping, what: str = ""):
        """The record of a ``to_dict`` mapping; ``what`` names where it came from in errors."""
        return cls(**cls._fields_of(data, what or cls.__name__))


@dataclass(frozen=True)
class Verdict(JsonRecord):
    """One finding of a paper, decided from a reproduction's numbers.

    Attributes:
        claim: the paper's claim, with the paper's numbers.
        holds: True or False by the claim's rule; None where the numbers it needs are missing.
        evidence: the numbers the rule compared, as a sentence.
    """

    claim: str
    holds: bool | None
    evidence: str

    def __post_init__(self) -> None:
        if not isinstance(self.claim, str) or not self.claim:
            raise GraspLabError(f"Verdict.claim must be a non-empty string, got {self.claim!r}")
        if self.holds not in (True, False, None):
            raise GraspLabError(f"Verdict.holds must be True, False or None, got {self.holds!r} for {self.claim!r}")
        if not isinstance(self.evidence, str):
            raise GraspLabError(f"Verdict.evidence must be a string, got {type(self.evidence).__name__}")
        object.__setattr__(self, "holds", None if self.holds is None else bool(self.holds))

    def to_dict(self) -> dict:
        """``{"claim", "holds", "evidence"}`` (``holds`` kept even when None)."""
        return {"claim": self.claim, "holds": self.holds, "evidence": self.evidence}
