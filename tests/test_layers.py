"""Imports run downward only, with no circles; python-control, CasADi and matplotlib stay where
they belong.

Every module of the package is read with ``ast`` (nothing is imported): module-level imports and
those inside functions alike, and string literals that name a module of the package (an import
by string, ``importlib.import_module("ideomotor_ctrl.x")``).  Each module belongs to the layer
of its first name under ``ideomotor_ctrl`` (:data:`LAYERS`, lowest first):

    core < plants < controllers < simulate < procedures < compare < cli < the package root

A module may import its own layer or a lower one.  The same-layer imports must form no cycle
(importing ``a.b.c`` runs the ``__init__`` of the package ``a.b`` too, so it counts).
Only ``iosys`` imports ``control``, only the NMPC (``nmpc``, ``epsac``, ``nmpc_ipopt``) and the
plants' CasADi form import ``casadi``, only the report and ``plotting`` import ``matplotlib``.

:data:`KNOWN_VIOLATIONS` lists what modules being rewritten elsewhere still do; a new violation
fails :func:`test_no_new_import_violations`, and an entry that no longer happens fails
:func:`test_known_violations_still_happen`, so that the set only shrinks.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

import ideomotor_ctrl

PACKAGE = "ideomotor_ctrl"
ROOT = Path(ideomotor_ctrl.__file__).parent

LAYERS: list[tuple[str, set[str]]] = [
    ("core", {"rls", "reservoir", "metrics", "targets", "validation", "state", "seeding", "ops",
              "registry", "protocols", "iosys", "plotting", "identification", "_version"}),
    ("plants", {"plants"}),
    ("controllers", {"controllers"}),
    ("simulate", {"simulate"}),
    ("procedures", {"procedures"}),
    ("compare", {"compare", "tuning"}),
    ("cli", {"cli"}),
]
"""The layers, lowest first, by the first name of a module under ``ideomotor_ctrl``."""

THIRD_PARTY: dict[str, tuple[str, ...]] = {
    "control": ("ideomotor_ctrl.iosys",),
    "casadi": ("ideomotor_ctrl.controllers.nmpc", "ideomotor_ctrl.controllers.epsac",
               "ideomotor_ctrl.controllers.nmpc_ipopt",
               "ideomotor_ctrl.plants.casadi_form"),
    "matplotlib": ("ideomotor_ctrl.compare.figures", "ideomotor_ctrl.plotting"),
}
"""Which modules (or packages) alone may import each heavy library."""

# What modules being rewritten by others still do (issue 27).  Empty it at integration: each
# entry that no longer happens fails test_known_violations_still_happen.
KNOWN_VIOLATIONS: set[tuple] = set()
"""Violations known at the time of writing, each with why it is there."""

_MODULE_NAME = re.compile(r"^ideomotor_ctrl(\.\w+)+$")


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES.get(name, Path()).name == "__init__.py"


def _resolve(module: str, level: int, target: str | None) -> str:
    """The absolute name of ``from <level dots><target> import ...`` in ``module``."""
    if level == 0:
        return target or ""
    base = module.split(".")
    if not _is_package(module):
        base = base[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([target] if target else []))


def _docstrings(tree: ast.AST) -> set[int]:
    """ids of the docstring nodes (their text names modules without importing them)."""
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
    return ids


def _type_checking_only(tree: ast.AST) -> set[int]:
    """Ids of the import statements under ``if TYPE_CHECKING:``: for annotations only, never run,
    so they make no cycle."""
    ids = set()
    for node in ast.walk(tree):
        if (isinstance(node, ast.If) and isinstance(node.test, ast.Name)
                and node.test.id == "TYPE_CHECKING"):
            ids |= {id(inner) for stmt in node.body for inner in ast.walk(stmt)}
    return ids


def imports_of(module: str, source: str) -> list[tuple[str, str]]:
    """``(kind, imported)`` for every import in ``source`` of ``module``: kind ``"import"`` (a
    statement, at any depth) or ``"by-string"`` (a string literal naming a package module);
    imported names are absolute, the package's resolved to a module where one is named."""
    tree = ast.parse(source)
    skip = _docstrings(tree) | _type_checking_only(tree)
    found = []
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            found += [("import", alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, node.level, node.module)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.append(("import", sub if sub in MODULES else base))
        elif (isinstance(node, ast.Constant) and isinstance(node.value, str)
              and id(node) not in skip and _MODULE_NAME.match(node.value)
              and node.value in MODULES):
            found.append(("by-string", node.value))
    return found


def layer_of(module: str) -> int:
    """Index of ``module``'s layer in :data:`LAYERS`; the package root sits above them all."""
    if module == PACKAGE:
        return len(LAYERS)
    first = module.split(".")[1]
    for index, (_, names) in enumerate(LAYERS):
        if first in names:
            return index
    raise AssertionError(f"module {module} is in no layer: add {first!r} to LAYERS in "
                         f"{Path(__file__).name}")


def _loaded_with(module: str, target: str) -> set[str]:
    """``target`` and the packages Python imports first to load it: those between the root
    (whose ``__init__`` only gathers the public names) and ``target``, less ``module``'s own."""
    parts = target.split(".")
    parents = {".".join(parts[:i]) for i in range(2, len(parts))}
    own = {".".join(module.split(".")[:i]) for i in range(2, module.count(".") + 2)}
    return {target} | (parents - own)


def _cycles(graph: dict[str, set[str]]) -> list[tuple[str, ...]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(tuple(sorted(component)))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def violations(sources: dict[str, str]) -> set[tuple]:
    """Every violation of the rules in the module docstring, for ``{module: source}``."""
    found: set[tuple] = set()
    graph: dict[str, set[str]] = {}
    for module, source in sources.items():
        for kind, target in imports_of(module, source):
            top = target.split(".")[0]
            if top in THIRD_PARTY:
                allowed = THIRD_PARTY[top]
                if not any(module == a or module.startswith(a + ".") for a in allowed):
                    found.add(("third-party", module, top))
                continue
            if top != PACKAGE or target == module:
                continue
            if kind == "by-string":
                found.add(("by-string", module, target))
            if layer_of(target) > layer_of(module):
                found.add(("upward", module, target))
            graph.setdefault(module, set()).update(_loaded_with(module, target))
    found |= {("cycle", component) for component in _cycles(graph)}
    return found


def _package_sources() -> dict[str, str]:
    return {name: path.read_text() for name, path in MODULES.items()}


def test_every_module_has_a_layer():
    for module in MODULES:
        layer_of(module)


def test_no_new_import_violations():
    new = violations(_package_sources()) - KNOWN_VIOLATIONS
    assert not new, ("imports against the layers (kind, module, imported): "
                     + "; ".join(map(str, sorted(new, key=str))))


def test_known_violations_still_happen():
    stale = KNOWN_VIOLATIONS - violations(_package_sources())
    assert not stale, f"fixed: remove from KNOWN_VIOLATIONS: {sorted(stale, key=str)}"


@pytest.mark.parametrize("module, source, expected", [
    ("ideomotor_ctrl.plants.base", "def f():\n    from ..simulate import simulate\n",
     {("upward", "ideomotor_ctrl.plants.base", "ideomotor_ctrl.simulate")}),
    ("ideomotor_ctrl.simulate", "import control\n",
     {("third-party", "ideomotor_ctrl.simulate", "control")}),
    ("ideomotor_ctrl.controllers.pid", "from matplotlib import pyplot\n",
     {("third-party", "ideomotor_ctrl.controllers.pid", "matplotlib")}),
    ("ideomotor_ctrl.compare.store", "import casadi as ca\n",
     {("third-party", "ideomotor_ctrl.compare.store", "casadi")}),
    ("ideomotor_ctrl.metrics", 'NAME = "ideomotor_ctrl.plants.base"\n',
     {("by-string", "ideomotor_ctrl.metrics", "ideomotor_ctrl.plants.base"),
      ("upward", "ideomotor_ctrl.metrics", "ideomotor_ctrl.plants.base")}),
    ("ideomotor_ctrl.iosys.loop", '"""Uses ideomotor_ctrl.simulate."""\nimport control\n',
     set()),
])
def test_each_rule_catches_its_violation(module, source, expected):
    """The checker on one edited module: each kind of violation is found, docstrings are not
    imports, and iosys may import control."""
    assert violations({module: source}) == expected


def test_a_cycle_is_found_at_any_depth():
    sources = {"ideomotor_ctrl.metrics": "def f():\n    from . import targets\n",
               "ideomotor_ctrl.targets": "from .metrics import mae\n"}
    assert violations(sources) == {("cycle", ("ideomotor_ctrl.metrics",
                                              "ideomotor_ctrl.targets"))}


def test_relative_imports_resolve_to_modules():
    found = imports_of("ideomotor_ctrl.plants.base",
                       "from ..ops import NUMPY\nfrom . import random_rnn\nfrom .. import iosys\n")
    assert found == [("import", "ideomotor_ctrl.ops"),
                     ("import", "ideomotor_ctrl.plants.random_rnn"),
                     ("import", "ideomotor_ctrl.iosys")]


def test_importing_the_package_loads_no_heavy_library():
    """``import ideomotor_ctrl`` stays lean: python-control, CasADi and matplotlib load on first
    use (iosys imports control inside its functions)."""
    code = ("import sys, ideomotor_ctrl\n"
            "print(sorted(m for m in ('control', 'casadi', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]"
