"""A study as a sequence of named stages in one folder, each cached and resumable.

A reproduction (``reproduce goins``, and the Morales and Baek studies after it) is a chain of
stages — sample, metrics, simulate, table, analysis, improvement, report — each a function with
typed inputs and outputs. :class:`StageRunner` runs them in the study's folder and owns what
they have in common, so a study states only its stages:

* a stage's *cache file* (relative to the folder) marks it finished; with ``resume`` a finished
  stage is skipped: its value is read back (``load``) or, where it has no loader, recomputed
  from the finished stages before it without rewriting its file;
* a value with a ``write`` is written whole or not at all (:func:`grasplab.util.atomic_write`),
  so a run killed at any point leaves finished files only; a stage that writes several files
  itself writes its cache file last;
* the seconds each stage took now (a skipped one shows its time of now, near 0) and the list
  of skipped stages, for the study's summary;
* progress: a skipped stage reports ``progress(name, 1, 1)``; a running stage reports its own
  units of work through the ``progress`` it is given.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from grasplab.util import Progress, atomic_write

__all__ = ["StageRunner"]

T = TypeVar("T")


class StageRunner:
    """Runs the stages of one study in ``out_dir``, in the order they are called.

    Args:
        out_dir: the study's folder (created).
        resume: skip the stages whose cache file exists.
        progress: ``progress(stage, done, total)``; a skipped stage reports ``(name, 1, 1)``.

    Attributes:
        timings: ``{stage: seconds}`` of every stage run so far, rounded to ms.
        skipped: the stages skipped on resume, in order.
    """

    def __init__(self, out_dir: str | Path, *, resume: bool = False, progress: Progress | None = None):
        self.out = Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.resume = bool(resume)
        self.progress = progress
        self.timings: dict[str, float] = {}
        self.skipped: list[str] = []

    def finished(self, cache: str | None) -> bool:
        """Whether a stage with this cache file is skipped: resuming and the file exists."""
        return cache is not None and self.resume and (self.out / cache).exists()

    def run(self, name: str, compute: Callable[[], T], *, cache: str | None = None,
            load: Callable[[Path], T] | None = None, write: Callable[[T, Path], object] | None = None) -> T:
        """Run one stage, or skip it when it is finished, and record its time.

        Args:
            name: the stage's name (timings, skipped, progress).
            compute: the stage's work, returning its value.
            cache: file (relative to the folder) whose existence marks the stage finished; None:
                the stage always runs.
            load: reads a finished stage's value from its cache file; None: a finished stage
                is recomputed (its file is not rewritten).
            write: ``write(value, path)`` writes the value to the cache file (atomically, via a
                temporary file); None: ``compute`` writes its own files, its cache file last.

        Returns:
            The stage's value.
        """
        t0 = time.perf_counter()
        if self.finished(cache):
            self.skipped.append(name)
            value = load(self.out / cache) if load is not None else compute()
            if self.progress is not None:
                self.progress(name, 1, 1)
        else:
            value = compute()
            if write is not None:
                atomic_write(self.out / cache, lambda tmp: write(value, tmp))
        self.timings[name] = round(time.perf_counter() - t0, 3)
        return value
