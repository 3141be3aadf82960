"""The package's architecture, checked from its source: layers, no import circle, module sizes.

Every ``import`` of a vibrobed module is read with ``ast``, at module level and inside
functions alike (a function-level import is still a dependency), except those under
``if TYPE_CHECKING:`` (annotations only). Dynamic imports (``importlib``) are not seen: the
engine registry finds the engines' kinds that way, by design.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import vibrobed

SRC = Path(vibrobed.__file__).parent
# the layers, lowest first: a module may import its own layer and the ones below, never one above
LAYERS = ("_version", "_compat", "files", "container", "_jit", "contact", "config", "engines", "runner", "study",
          "analysis", "viz", "reproduction", "cli", "__init__")
# what config reads of the engines: their names and descriptions (no compiled code)
CONFIG_MAY_READ = {"vibrobed.engines.registry", "vibrobed.engines"}
MAX_LINES = 500


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> list[tuple[str, list[str]]]:
    """The vibrobed imports of ``path``: (absolute module, names imported from it) pairs."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for b in node.body for n in ast.walk(b))
    me = _module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out: list[tuple[str, list[str]]] = []
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            out.extend((a.name, []) for a in node.names if a.name.split(".")[0] == "vibrobed")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "vibrobed":
                continue
            out.append((mod, [a.name for a in node.names]))
    return out


FILES = {_module_name(p): p for p in SRC.rglob("*.py")}


def _graph() -> dict[str, set[str]]:
    files = FILES
    graph = {}
    for name, path in files.items():
        deps = set()
        for mod, names in _imports(path):
            subs = {f"{mod}.{n}" for n in names if f"{mod}.{n}" in files}
            deps |= subs
            if len(subs) < len(names) or not names:  # names defined in ``mod`` itself
                deps.add(mod)
        graph[name] = {d for d in deps if d in files and d != name}
    return graph


GRAPH = _graph()


def _layer(module: str) -> int:
    parts = module.split(".")
    top = parts[1] if len(parts) > 1 else "__init__"
    return LAYERS.index(top)


def test_every_module_sits_in_a_layer():
    assert all(_layer(m) >= 0 for m in GRAPH)
    assert {"vibrobed.engines.base", "vibrobed.engines.registry", "vibrobed.runner.protocol"} <= set(GRAPH)


def test_no_import_circle():
    """Depth-first search for a cycle; the message names one."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in sorted(GRAPH[m]):
            if d.startswith("vibrobed.") and d.count(".") >= 1 and d in GRAPH:
                # importing a submodule runs its packages' __init__ first: not a dependency of the importer on them
                if state.get(d) == 1:
                    return stack[stack.index(d):] + [d]
                if d not in state:
                    found = visit(d)
                    if found:
                        return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(GRAPH):
        if m not in state:
            cycle = visit(m)
            assert cycle is None, " -> ".join(cycle)


def test_no_module_imports_a_higher_layer():
    bad = []
    for m, deps in GRAPH.items():
        if m == "vibrobed" or m.startswith("vibrobed._compat"):
            continue  # the package's front door and the 0.2 aliases import every layer
        for d in deps:
            if d == "vibrobed":
                bad.append(f"{m} -> vibrobed (the package's front door)")
            elif _layer(d) > _layer(m) and not (m.startswith("vibrobed.config") and d in CONFIG_MAY_READ):
                bad.append(f"{m} -> {d}")
    assert not bad, "\n".join(sorted(bad))


def test_config_imports_nothing_compiled():
    """Everything config reaches (transitively) is pure Python: no numba, no kernel module."""
    seen: set[str] = set()
    todo = [m for m in GRAPH if m.startswith("vibrobed.config")]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo.extend(GRAPH[m])
    compiled = {m for m, path in FILES.items() if "import numba" in path.read_text(encoding="utf-8")
                or "from numba" in path.read_text(encoding="utf-8") or "vibrobed._jit" in GRAPH[m]}
    assert "vibrobed._jit" in compiled and "vibrobed.engines.soft.kernels.integrators" in compiled
    assert not (seen & compiled), sorted(seen & compiled)


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_modules_are_small(path):
    n = len(path.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(SRC)} has {n} lines (at most {MAX_LINES}: split it by job)"


def test_the_runner_results_and_cli_never_ask_which_engine():
    """No branch on the engine's name outside the engines and the config's schema (the contract's point)."""
    offenders = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith(("engines/", "config/")):
            continue
        text = path.read_text(encoding="utf-8")
        for needle in ('engine == "event"', 'engine == "soft"', "engine != ", 'getattr(sim, "engine"'):
            if needle in text:
                offenders.append(f"{rel}: {needle}")
    assert not offenders, offenders


BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.mark.skipif(not BENCHMARKS.is_dir(), reason="benchmarks/ is not beside the tests (installed package)")
def test_benchmarks_use_public_names_and_no_path_hacks():
    """What a benchmark needs is public API: no ``_name`` imported from vibrobed, no private
    module, no attribute ``obj._name`` read, no ``sys.path`` edited."""
    found = []
    for path in sorted(BENCHMARKS.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "vibrobed":
                private = [p for p in node.module.split(".") if p.startswith("_") and p != "__init__"]
                private += [a.name for a in node.names if a.name.startswith("_")]
                found += [f"{path.name}: from {node.module} import {p}" for p in private]
            elif isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
                owner = ast.unparse(node.value)
                if owner != "self":  # a benchmark's own classes may keep private state
                    found.append(f"{path.name}:{node.lineno}: {owner}.{node.attr}")
            elif isinstance(node, ast.Attribute) and ast.unparse(node) == "sys.path":
                found.append(f"{path.name}:{node.lineno}: sys.path")
    assert not found, found
