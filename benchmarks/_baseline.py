"""Run a benchmark against a baseline git revision, side by side in one run.

``--baseline-rev REV`` names any revision git knows (a commit, tag or branch). The revision is
checked out into a temporary ``git worktree`` (removed afterwards), and the benchmark's timed
part runs in subprocesses that import ``grasplab`` from either this checkout's ``src`` or the
baseline's (``PYTHONPATH``), alternating, so that both see the same machine load. The script
that runs in the subprocess is always this checkout's: only the library differs, so the timed
part may only use names that exist in both revisions.

    with baseline_checkout(args.baseline_rev) as base:
        for r in range(rounds):
            for label, src in alternate([("now", SRC), ("base", base)], r):
                result = run_in(src, __file__, ["--child", ...])
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Iterator, Sequence

import grasplab

BENCHMARKS = Path(__file__).resolve().parent
REPO = BENCHMARKS.parent
SRC = REPO / "src"


def add_baseline_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--baseline-rev REV`` to a benchmark's parser (default: no baseline)."""
    parser.add_argument("--baseline-rev", default=None, metavar="REV",
                        help="git revision to run side by side with this checkout (checked out into a "
                             "temporary worktree, removed afterwards)")


def _git(*args: str) -> str:
    res = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"git {' '.join(args)} failed: {res.stderr.strip()}")
    return res.stdout.strip()


def resolve(rev: str) -> str:
    """The full commit id of ``rev`` (SystemExit naming ``rev`` when git does not know it)."""
    return _git("rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}")


def short(rev: str) -> str:
    """The abbreviated commit id of ``rev``, as BENCHMARKS.md names baselines."""
    return _git("rev-parse", "--short", resolve(rev))


@contextlib.contextmanager
def baseline_checkout(rev: str | None) -> Iterator[Path | None]:
    """The ``src`` folder of revision ``rev`` in a temporary worktree; None when ``rev`` is None.

    Args:
        rev: a git revision of this repository, or None.

    Yields:
        The worktree's ``src`` folder (to put on ``PYTHONPATH``), or None. The worktree and its
        folder are removed on exit, also after an error.
    """
    if rev is None:
        yield None
        return
    commit = resolve(rev)
    parent = Path(tempfile.mkdtemp(prefix="grasplab-baseline-"))
    tree = parent / commit[:12]
    _git("worktree", "add", "--detach", "--quiet", str(tree), commit)
    try:
        src = tree / "src"
        if not (src / "grasplab").is_dir():
            raise SystemExit(f"revision {rev} has no src/grasplab")
        yield src
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)],
                       capture_output=True, text=True)
        shutil.rmtree(parent, ignore_errors=True)
        subprocess.run(["git", "-C", str(REPO), "worktree", "prune"], capture_output=True, text=True)


def alternate(pairs: Sequence, k: int) -> list:
    """``pairs`` in order for even ``k``, reversed for odd ``k`` (so neither side always goes first)."""
    return list(pairs) if k % 2 == 0 else list(pairs)[::-1]


def run_in(src: Path, script: str | Path, args: Sequence[str]) -> dict:
    """Run ``script args`` in a fresh interpreter that imports ``grasplab`` from ``src``.

    Args:
        src: a ``src`` folder (this checkout's ``SRC`` or a baseline's).
        script: the benchmark script (this checkout's).
        args: its arguments; the child prints one JSON object as its last line of stdout.

    Returns:
        That JSON object. SystemExit with the child's error output when it fails or when it
        imported ``grasplab`` from somewhere other than ``src``.
    """
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(src), str(BENCHMARKS)]))
    res = subprocess.run([sys.executable, str(script), *args], env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"{Path(script).name} {' '.join(args)} with {src} failed:\n{res.stderr[-4000:]}")
    lines = res.stdout.strip().splitlines()
    if not lines:
        raise SystemExit(f"{Path(script).name} {' '.join(args)} with {src} printed nothing")
    out = json.loads(lines[-1])
    where = out.get("grasplab")
    if where is not None and not Path(where).resolve().is_relative_to(Path(src).resolve()):
        raise SystemExit(f"the child imported grasplab from {where}, not from {src}")
    return out


def grasplab_location() -> str:
    """Where this interpreter imports ``grasplab`` from (a child reports it to ``run_in``)."""
    return str(Path(grasplab.__file__).resolve().parent)
