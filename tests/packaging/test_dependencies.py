"""pyproject.toml declares what the code imports, by layer, and constraints.txt pins all of it.

Read from the source (the import statements) and from the installed distributions' metadata,
so a new import without a declaration, or a simulator import on the core's path, fails here
before a user's `pip install grasplab` does.
"""

import ast
import importlib.metadata
import re
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "grasplab"
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]

#: The layers `pip install grasplab` must run without any extra (docs/install.md).
CORE_LAYERS = ("util", "data", "learn", "evaluate", "analysis", "report")
#: grasplab layers that need grasplab[sim]; a core layer imports none of them at module level.
SIM_LAYERS = ("sim", "geometry", "hands", "robots", "perception", "grasps", "search", "experiments")
SIM_PACKAGES = {"mujoco", "trimesh", "coacd", "networkx", "ray"}


def _requirements(extra: str | None) -> dict[str, Requirement]:
    reqs = PROJECT["dependencies"] if extra is None else PROJECT["optional-dependencies"][extra]
    out = {}
    for text in reqs:
        r = Requirement(text)
        if canonicalize_name(r.name) != "grasplab":  # [test] names the other extras
            out[canonicalize_name(r.name)] = r
    return out


CORE = _requirements(None)
ALL = dict(CORE)
for _extra in PROJECT["optional-dependencies"]:
    ALL.update(_requirements(_extra))


def _imports(path: Path, module_level_only: bool) -> set[str]:
    """Top-level names of the absolute imports in ``path`` (module level only, or anywhere)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    nodes = tree.body if module_level_only else list(ast.walk(tree))
    names = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


_PROVIDERS = importlib.metadata.packages_distributions()  # top-level module -> distributions


def _distributions(top: str) -> set[str]:
    return {canonicalize_name(d) for d in _PROVIDERS.get(top, [])}


def _third_party(names: set[str]) -> set[str]:
    tops = {n.split(".")[0] for n in names}
    return {t for t in tops if t not in sys.stdlib_module_names and t not in ("grasplab", "__future__")}


def test_every_imported_package_is_declared():
    undeclared = {}
    for path in sorted(SRC.rglob("*.py")):
        for top in _third_party(_imports(path, module_level_only=False)):
            dists = _distributions(top)
            assert dists, f"{path.relative_to(ROOT)} imports {top!r}, which no installed distribution provides"
            if not dists & set(ALL):
                undeclared.setdefault(top, []).append(str(path.relative_to(ROOT)))
    assert not undeclared, f"imported but not declared in pyproject.toml: {undeclared}"


def test_the_core_declares_no_simulator_and_the_extras_hold_them():
    assert not SIM_PACKAGES & set(CORE), "the core install must not need MuJoCo, trimesh, CoACD or Ray"
    assert {"mujoco", "trimesh", "networkx", "coacd"} <= set(_requirements("sim"))
    assert set(_requirements("ray")) == {"ray"}
    test_extra = PROJECT["optional-dependencies"]["test"]
    everything = {"sim", "ray"} | (set(PROJECT["optional-dependencies"]) - {"test"})
    named = [set(m.group(1).split(",")) for t in test_extra if (m := re.fullmatch(r"grasplab\[(.*)\]", t.replace(" ", "")))]
    assert named and set.union(*named) == everything, "[test] installs every other extra"


@pytest.mark.parametrize("layer", CORE_LAYERS)
def test_core_layers_import_only_core_packages_at_module_level(layer):
    for path in sorted((SRC / layer).rglob("*.py")):
        names = _imports(path, module_level_only=True)
        where = path.relative_to(ROOT)
        for top in _third_party(names):
            assert _distributions(top) & set(CORE), f"{where} imports {top!r}, which the core does not declare"
        sim = sorted(n for n in names if n.split(".")[:2] in [["grasplab", s] for s in SIM_LAYERS])
        assert not sim, f"{where} imports {sim}, which need grasplab[sim]"


def test_every_declared_package_is_pinned_in_constraints():
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, _, version = line.partition("==")
            pins[canonicalize_name(name)] = version
    for name, req in ALL.items():
        assert name in pins, f"{name} is declared in pyproject.toml but not pinned in constraints.txt"
        assert req.specifier.contains(pins[name], prereleases=True), f"{name}=={pins[name]} is outside {req}"
