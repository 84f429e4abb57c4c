"""The package's architecture: every module imports, no import cycle between the subpackages
(kernel, materials, driver, lab, calibration, analysis, paper, io, fe, cli) nor between
modules, and one module only (hmicro.kernel.api) imports the compiled kernel. Imports are read
from the source (ast), function-level (lazy) imports included: a lazy import still ties two
layers together."""
from __future__ import annotations

import ast
import importlib
import importlib.util
from pathlib import Path

import pytest

import hmicro

PKG = Path(hmicro.__file__).resolve().parent


def _modules() -> dict[str, Path]:
    out = {}
    for f in sorted(PKG.rglob("*.py")):
        rel = f.relative_to(PKG).with_suffix("")
        parts = ["hmicro", *rel.parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


MODULES = _modules()


def _is_module(name: str) -> bool:
    if name in MODULES:
        return True
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def _imports(name: str, path: Path) -> set[str]:
    """hmicro modules imported by module ``name`` (absolute names)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("hmicro")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("hmicro"):
                continue
            for a in node.names:
                sub = f"{mod}.{a.name}"
                found.add(sub if _is_module(sub) else mod)
    found.discard(name)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _unit(name: str) -> str:
    """The subpackage (hmicro.driver, ...) or top-level module (hmicro._errors) of a module."""
    parts = name.split(".")
    return ".".join(parts[:2])


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of a directed graph, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if state.get(m) is None:
                c = visit(m)
                if c:
                    return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if state.get(n) is None:
            c = visit(n)
            if c:
                return c
    return None


@pytest.mark.parametrize("name", [n for n in MODULES if not n.endswith("__main__")])
def test_every_module_imports(name):
    importlib.import_module(name)


def test_the_walk_sees_the_imports():
    """The ast walk finds what the modules import (a walk that found nothing would pass the
    cycle tests below whatever the code)."""
    assert "hmicro._kernel" in GRAPH["hmicro.kernel.api"]
    assert "hmicro.driver.point" in GRAPH["hmicro.driver.results"]
    assert "hmicro.paper.runs" in GRAPH["hmicro.paper.figures"]
    assert "hmicro.io.spec" in GRAPH["hmicro.cli.main"]          # a lazy import


def test_no_cycle_between_subpackages():
    units: dict[str, set[str]] = {}
    for name, deps in GRAPH.items():
        if name == "hmicro":                 # the root re-exports the public names
            continue
        u = _unit(name)
        units.setdefault(u, set()).update(_unit(d) for d in deps
                                          if _unit(d) not in (u, "hmicro"))
    assert _cycle(units) is None, f"import cycle between subpackages: {_cycle(units)}"


def test_no_cycle_between_modules():
    graph = {n: {d for d in deps if d != "hmicro"} for n, deps in GRAPH.items()
             if n != "hmicro"}
    assert _cycle(graph) is None, f"import cycle between modules: {_cycle(graph)}"


def test_figures_depend_on_runs_never_the_reverse():
    assert "hmicro.paper.runs" in GRAPH["hmicro.paper.figures"]
    assert not {d for d in GRAPH["hmicro.paper.runs"] if d.startswith("hmicro.paper")}


def test_one_module_imports_the_compiled_kernel():
    for compiled in ("hmicro._kernel", "hmicro._point"):
        users = sorted(n for n, deps in GRAPH.items() if compiled in deps)
        assert users == ["hmicro.kernel.api"], compiled


def test_the_kernel_layer_imports_nothing_above_it():
    allowed = {"hmicro._kernel", "hmicro._point", "hmicro._errors", "hmicro.kernel", "hmicro.kernel.api",
               "hmicro.kernel.layouts"}
    for name in ("hmicro.kernel", "hmicro.kernel.api", "hmicro.kernel.layouts"):
        assert GRAPH[name] <= allowed, (name, GRAPH[name] - allowed)
