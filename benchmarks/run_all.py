"""Run the benchmark commands written in BENCHMARKS.md, one at a time, and time each.

    .venv/bin/python benchmarks/run_all.py            # every "Quick check" command (make bench)
    .venv/bin/python benchmarks/run_all.py --full     # every command of the tables (long)
    .venv/bin/python benchmarks/run_all.py --list     # print them, run nothing

The commands are read from BENCHMARKS.md itself, so the document and what is run cannot drift
apart; each runs as written, from the repository's root. The figures each prints are for
BENCHMARKS.md's rows; this script only reports which commands ran and how long each took.
"""

from __future__ import annotations

import argparse
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
QUICK = re.compile(r"^Quick check[^`]*`([^`]+)`")
ROW = re.compile(r"^\|(?:[^|]*\|){3}\s*`([^`]+)`\s*\|")


def commands(text: str, full: bool) -> list[str]:
    """The quick-check commands of ``text`` (BENCHMARKS.md), or with ``full`` its tables' commands,
    in order of appearance, each once."""
    pattern = ROW if full else QUICK
    found = [m.group(1) for line in text.splitlines() if (m := pattern.match(line.strip()))]
    return list(dict.fromkeys(found))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the tables' commands instead of the quick checks")
    ap.add_argument("--list", action="store_true", help="print the commands, run nothing")
    ap.add_argument("--match", default="", help="only commands containing this text")
    args = ap.parse_args()
    cmds = [c for c in commands((REPO / "BENCHMARKS.md").read_text(), args.full) if args.match in c]
    if args.list:
        print("\n".join(cmds))
        return 0
    failed, took = [], []
    for cmd in cmds:
        print(f"== {cmd}", flush=True)
        start = time.perf_counter()
        rc = subprocess.run(shlex.split(cmd), cwd=REPO, check=False).returncode
        took.append((cmd, time.perf_counter() - start, rc))
        if rc != 0:
            failed.append(cmd)
    print("\n".join(f"{'ok    ' if rc == 0 else 'FAILED'} {secs:7.1f} s  {cmd}" for cmd, secs, rc in took))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
