"""The layers of docs/ARCHITECTURE.md, read from the code's own imports (every ``import`` and ``from … import``,
at any depth, lazy ones inside functions included).

- ``core`` imports nothing of the project;
- the pure aircraft modules (specs, the longitudinal model, impairments, the registry, the wind profile) import
  only ``core``
  and each other;
- the plants (``aircraft.jsbsim.*``, ``aircraft.design_plant``) import only those two layers and their own
  parts — never a law, the landing layer or the applications;
- the laws (``guidance``) import only ``core``, the aircraft spec types and the longitudinal model, and each
  other — never JSBSim (not even through a module that imports it), never a plant, the aircraft registry,
  the impairments or the landing layer (the law registry and its factories live there);
- ``telemetry`` imports only ``core``; ``hover`` and ``multiagent`` only ``core``, ``guidance`` and
  themselves (``telemetry`` where they publish);
- ``landing`` is on top and may import anything.

And the fast paths follow the project's rules: no ``exec(``, no numba private option ``_nrt``, no
``__class__`` assignment, anywhere in the packages.
"""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("core", "aircraft", "guidance", "landing", "telemetry", "hover", "multiagent")

PURE_AIRCRAFT = ("aircraft.spec", "aircraft.longitudinal", "aircraft.impairments", "aircraft.registry",
                 "aircraft.wind_profile", "aircraft.c182", "aircraft.c172p", "aircraft.pa28", "aircraft.design", "aircraft")
PLANTS = ("aircraft.jsbsim", "aircraft.design_plant")


def _modules():
    out = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            rel = p.relative_to(ROOT).with_suffix("")
            name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
            out[name] = p
    return out


MODULES = _modules()


def _imports(path: Path) -> set[str]:
    """Every module name ``path`` imports (``from a.b import c`` gives a.b and a.b.c when that is a module)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in MODULES)
    return names


IMPORTS = {name: _imports(path) for name, path in MODULES.items()}


def _project(names):
    return {n for n in names if n.split(".")[0] in PACKAGES}


def _in(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _layer(name: str) -> str:
    if _in(name, ("core",)):
        return "core"
    if _in(name, PLANTS):
        return "plant"
    if name in PURE_AIRCRAFT:
        return "aircraft"
    return name.split(".")[0]


#: what each layer may import (of the project)
ALLOWED = {
    "core": lambda n: _in(n, ("core",)),
    "aircraft": lambda n: _in(n, ("core",)) or n in PURE_AIRCRAFT,
    "plant": lambda n: _in(n, ("core",)) or n in PURE_AIRCRAFT or _in(n, PLANTS),
    "guidance": lambda n: _in(n, ("core", "guidance")) or n in ("aircraft.spec", "aircraft.longitudinal"),
    "telemetry": lambda n: _in(n, ("core", "telemetry")),
    "hover": lambda n: _in(n, ("core", "guidance", "hover", "telemetry")),
    "multiagent": lambda n: _in(n, ("core", "guidance", "multiagent", "telemetry")),
    "landing": lambda n: True,
}


def test_the_packages_are_all_read():
    assert {"core.state", "aircraft.spec", "aircraft.jsbsim.plant", "guidance.sdre_path", "landing.loop",
            "telemetry.sink", "hover.sim", "multiagent.sim"} <= set(MODULES)
    assert sum(len(v) for v in IMPORTS.values()) > 200


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_imports_upward(name):
    layer = _layer(name)
    bad = sorted(n for n in _project(IMPORTS[name]) if not ALLOWED[layer](n))
    assert bad == [], f"{name} ({layer} layer) imports {bad}"


def _closure(name: str, seen=None) -> set[str]:
    seen = set() if seen is None else seen
    for n in IMPORTS.get(name, ()):
        if n not in seen:
            seen.add(n)
            if n in MODULES:
                _closure(n, seen)
    return seen


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _in(n, ("guidance", "core", "telemetry"))))
def test_laws_core_and_telemetry_never_reach_jsbsim(name):
    """Not by a direct import, nor through any module they import (the closure of their imports)."""
    reached = _closure(name)
    assert not any(n == "jsbsim" or n.startswith("jsbsim.") for n in reached), name
    assert not any(_in(n, PLANTS) for n in reached), name


def _cycles(imports=None) -> list[list[str]]:
    """The import cycles among the project's modules (each strongly connected component of two or more), by
    Tarjan's algorithm on ``imports`` (default IMPORTS: module → the names it imports)."""
    imports = IMPORTS if imports is None else imports
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(n for n in imports[v] if n in imports and n != v and not v.startswith(n + ".")):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(imports):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    """Not even within a package, lazy imports included: each module can be read after the ones it imports.
    (A package's ``__init__`` importing its own modules is not a cycle: the modules import it by being in it.)"""
    assert _cycles() == []
    # the check itself: the cycle main had in telemetry (link took its default from options, which opens links)
    assert _cycles({"telemetry.link": {"telemetry.options"}, "telemetry.options": {"telemetry.link", "core"},
                    "core": set()}) == [["telemetry.link", "telemetry.options"]]


def test_the_checker_sees_an_upward_import(tmp_path):
    """The check itself: a law importing the landing layer or JSBSim is found."""
    p = tmp_path / "law.py"
    p.write_text("import math\ndef f():\n    from landing.laws import LAWS\n    import jsbsim\n")
    names = _imports(p)
    assert "landing.laws" in names and "jsbsim" in names
    assert not ALLOWED["guidance"]("landing.laws")


@pytest.mark.parametrize("pattern, why", [(r"\bexec\(", "exec"), (r"_nrt\b", "numba's private option _nrt"),
                                          (r"__class__\s*=", "a __class__ assignment")])
def test_no_hacks_in_the_packages(pattern, why):
    found = [f"{name}:{i}" for name, path in MODULES.items()
             for i, line in enumerate(path.read_text().splitlines(), 1) if re.search(pattern, line)]
    assert found == [], f"{why} in {found}"
