"""The one progress protocol: ``progress(stage, done, total)``.

Every long call in grasplab takes ``progress: Progress | None`` and calls it in the calling
process after each finished unit of work, with a short stage name ("holdout", "shake", ...),
the units done so far and the total. Callers that show one bar per stage key it on ``stage``.
"""

from __future__ import annotations

from typing import Protocol


class Progress(Protocol):
    """Called after each finished unit of work: ``stage`` names the work, ``done`` of ``total``."""

    def __call__(self, stage: str, done: int, total: int) -> None: ...

