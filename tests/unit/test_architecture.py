"""The package's shape, read from its source with the AST: no function takes more than
``MAX_PARAMETERS`` parameters, and no two modules import each other, directly or through
others. Every import counts, those inside functions too (an import moved into a function to
dodge a cycle still ties the two layers together); only ``if TYPE_CHECKING:`` blocks do not.

The architecture issue (15) lands in steps: ``KNOWN_OVER`` and ``KNOWN_CYCLES`` list what is
left to fix, and may only shrink. A fixed entry must be removed from them (a test says so).
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGE = "perifrac"

#: what the architecture issue has still to fix: functions over the limit, with their counts
KNOWN_OVER: dict[str, int] = {}

#: ... and the import cycles, as sets of modules that may still import each other
KNOWN_CYCLES: list[set[str]] = []

#: the most parameters a function may take, ``self`` and ``cls`` not counted (issue 15's rule:
#: a kernel that needs more takes a named bundle of arrays)
MAX_PARAMETERS = 12


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted((SRC / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.Module):
    """Every import statement of a module, outside ``if TYPE_CHECKING:`` blocks."""
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_type_checking(node):
            skip |= {id(k) for m in node.body for k in ast.walk(m)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom) and id(node) not in skip:
            yield node


def import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        is_pkg = path.name == "__init__.py"
        here = name.split(".") if is_pkg else name.split(".")[:-1]
        edges = set()
        for node in _imports(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:
                    base = ".".join(here[: len(here) - node.level + 1] + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                           for a in node.names]  # fmt: skip
            edges |= {t for t in targets if t in modules and t != name}
        graph[name] = edges
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def parameter_counts() -> dict[str, int]:
    """``module:function`` -> its parameter count, for every function over the limit."""
    over = {}
    for name, path in _modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                a = node.args
                params = [*a.posonlyargs, *a.args, *a.kwonlyargs]
                count = sum(p.arg not in ("self", "cls") for p in params)
                count += (a.vararg is not None) + (a.kwarg is not None)
                if count > MAX_PARAMETERS:
                    over[f"{name}:{node.name}"] = count
    return over


def _within_known(cycle: list[str]) -> bool:
    return any(set(cycle) <= known for known in KNOWN_CYCLES)


def test_the_checks_see_the_package():
    graph = import_graph()
    assert "perifrac.run.driver" in graph
    assert "perifrac.model" in graph["perifrac.run.driver"]


def test_cycles_are_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_new_import_cycle():
    assert [c for c in cycles(import_graph()) if not _within_known(c)] == []


def test_known_cycles_are_still_there():
    """A known cycle that is gone must leave KNOWN_CYCLES."""
    found = [set(c) for c in cycles(import_graph())]
    for known in KNOWN_CYCLES:
        assert any(c <= known and len(c) > 1 for c in found), sorted(known)


def test_no_new_function_over_the_parameter_limit():
    over = parameter_counts()
    assert {k: v for k, v in over.items() if v > KNOWN_OVER.get(k, MAX_PARAMETERS)} == {}


def test_known_overs_are_still_over():
    """A function brought under the limit must leave KNOWN_OVER."""
    over = parameter_counts()
    assert [k for k in KNOWN_OVER if k not in over] == []
