"""Stopwatches and the machine's description, shared by every benchmark script.

On a shared machine a time means little without the load it was taken under, so every figure
is printed with ``load()`` and every BENCHMARKS.md row names ``machine()``.
"""

from __future__ import annotations

import datetime as dt
import os
import platform
import time
from typing import Callable


def clocked(fn: Callable, clock: list[float]) -> Callable:
    """``fn`` that adds the wall seconds of every call to ``clock[0]``.

    Used to split a run's time by part: wrap the part's function (for example
    ``grasplab.metrics.compute.wrench_space_batch``), run the whole, read ``clock[0]``.
    """

    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            clock[0] += time.perf_counter() - start

    return wrapper


def best_of(fn: Callable[[], object], repeats: int) -> float:
    """The least wall time [s] of ``repeats`` calls of ``fn()`` (the least disturbed run)."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def load_average() -> list[float]:
    """The 1-, 5- and 15-minute load averages (NaN where the platform has none)."""
    if not hasattr(os, "getloadavg"):
        return [float("nan")] * 3
    return [round(v, 2) for v in os.getloadavg()]


def load() -> str:
    """``"load 1.2/1.3/1.4"``: the load averages, for a printed figure."""
    return "load %.1f/%.1f/%.1f" % tuple(load_average())


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), or what ``platform`` knows."""
    try:
        with open("/proc/cpuinfo") as fh:
            return next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")),
                        platform.processor())
    except OSError:
        return platform.processor()


def machine() -> str:
    """``"2 cores (AMD EPYC ...)"``: the machine column of a BENCHMARKS.md row."""
    return f"{os.cpu_count()} cores ({cpu_model()})"


def today() -> str:
    """The date column of a BENCHMARKS.md row (ISO, UTC)."""
    return dt.datetime.now(dt.timezone.utc).date().isoformat()


def row(figure: str, value: str, ratio: str, command: str) -> str:
    """One BENCHMARKS.md row: figure | value | ratio | command | date | machine, with the load."""
    return f"| {figure} | {value} | {ratio} | `{command}` | {today()} | {machine()}, {load()} |"
