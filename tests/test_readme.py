"""The README's Python quick start runs as written, and the front door exports what it promises."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import grasplab

README = Path(__file__).resolve().parents[1] / "README.md"


def _quick_start() -> str:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## In Python"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_quick_start_is_short_and_uses_the_front_door():
    code = _quick_start()
    assert code.startswith("import grasplab as gl")
    assert len(code.strip().splitlines()) <= 15
    for name in re.findall(r"\bgl\.(\w+)", code):
        assert name in grasplab.__all__, name


def test_front_door_names_resolve_and_import_is_lazy():
    for name in grasplab.__all__:
        assert getattr(grasplab, name) is not None, name
    # a bare import loads no layer: worker processes and the CLI import this package first
    out = subprocess.run([sys.executable, "-c", "import sys, grasplab; print(sorted(m for m in sys.modules "
                          "if m.startswith(('grasplab.', 'sklearn', 'mujoco', 'matplotlib'))))"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['grasplab.errors']"


@pytest.mark.slow
def test_quick_start_runs(tmp_path):
    result = subprocess.run([sys.executable, "-c", _quick_start()], cwd=tmp_path, capture_output=True, text=True,
                            timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    assert result.returncode == 0, result.stderr[-3000:]
    lines = result.stdout.strip().splitlines()
    assert lines[0].split() == ["grasp_id", "p_good", "latent_var", "good"]
    assert len(lines) == 6  # the five best candidates
    p = [float(line.split()[2]) for line in lines[1:]]
    assert p == sorted(p, reverse=True) and all(0.0 <= v <= 1.0 for v in p)
    assert (tmp_path / "runs" / "bottle").is_dir()
