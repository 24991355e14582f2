"""The package's shape, read from its source with the AST.

- Layers (``docs/architecture.md``): every module belongs to a layer of :data:`LAYERS`, and
  imports only modules of its own layer or of the layers below it. Every import counts:
  those inside functions (an import moved into a function to dodge a cycle still ties the
  two layers together) and those under ``if TYPE_CHECKING:`` (a type names the layer it
  comes from).
- No import cycle, within a layer or across layers.
- No branch on ``solver.type`` outside the schema and the solver registry: the other layers
  ask the solver class (``perifrac.solvers.interface.Solver``).
- No function takes more than :data:`MAX_PARAMETERS` parameters.

Nothing is exempt (issue 28 emptied the list of upward imports left to fix).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"
DOCS = Path(__file__).resolve().parents[2] / "docs" / "architecture.md"
PACKAGE = "perifrac"

#: the layers, bottom up: a module may import its own layer and those before it. A name
#: covers a module and, for a package, everything in it (the longest name that matches
#: decides); ``perifrac`` is the package's ``__init__.py`` alone. The order is the one the
#: code satisfies (issue 28, item 4), which differs from the first table of
#: docs/architecture.md in four moves: kernels sit between the material (their generic
#: ``particle_force``, material/interface.py) and the model (``Model.kernels``, a
#: ``kernels.backend.Backend``); ``case.py`` joins ``build.py`` (its warnings measure the body,
#: ``geometry.shapes``); ``output/`` sits below ``build.py`` and ``run/``, which write through
#: it, and imports only the base, input and body layers; ``reference/`` sits between the
#: solvers (its FEM solves with ``solvers.linear``) and ``run/`` (the summary's Timoshenko
#: deflection), while ``calibration/`` and ``verify/`` run cases and stay above ``run/``.
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    (
        "base",
        (
            "perifrac.errors",
            "perifrac.version",
            "perifrac.process",
            "perifrac.serial",
            "perifrac.numba_cache",
            "perifrac.manual",
        ),
    ),
    ("input", ("perifrac.choices", "perifrac.schema", "perifrac.examples")),
    ("body", ("perifrac.geometry", "perifrac.bonds", "perifrac.conditions")),
    # below the material: a material may import a damage model, not the reverse
    ("damage", ("perifrac.damage",)),
    ("material", ("perifrac.material",)),
    ("kernels", ("perifrac.kernels",)),
    ("model", ("perifrac.model", "perifrac.gauges")),
    ("solvers", ("perifrac.solvers", "perifrac.loading", "perifrac.contact")),
    ("reference", ("perifrac.reference",)),
    ("output", ("perifrac.output",)),
    ("build", ("perifrac.case", "perifrac.build", "perifrac.resources")),
    ("parallel", ("perifrac.parallel",)),
    ("run", ("perifrac.run",)),
    ("references", ("perifrac.calibration", "perifrac.verify")),
    ("front ends", ("perifrac.cli", "perifrac.bench", "perifrac")),
]

#: the modules that may branch on ``solver.type``: the schema's tagged union, and the
#: registry that maps a tag to its class
SOLVER_TYPE_OWNERS = ("perifrac.schema", "perifrac.solvers.registry")

#: the modules that may branch on ``material.model``: the schema's tagged union, the material
#: registry and the factories (a name covers a package's modules)
MATERIAL_MODEL_OWNERS = ("perifrac.schema", "perifrac.build.registry", "perifrac.build.materials")
#: the built-in ``material.model`` names (perifrac.schema.MATERIAL_SCHEMAS)
MATERIAL_MODELS = {"bond", "lps"}

#: the most parameters a function may take, ``self`` and ``cls`` not counted (issue 15's rule:
#: a kernel that needs more takes a named bundle of arrays)
MAX_PARAMETERS = 12


def _modules(src: Path = SRC, package: str = PACKAGE) -> dict[str, Path]:
    """Dotted module name -> its file, for every module of ``package`` under ``src``."""
    out = {}
    for path in sorted((src / package).rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _imports(tree: ast.Module):
    """Every import statement of a module: at the top, inside functions and classes, and under
    ``if TYPE_CHECKING:``."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node


def import_graph(src: Path = SRC, package: str = PACKAGE) -> dict[str, dict[str, int]]:
    """Module -> {package module it imports: the line of its first such import}."""
    modules = _modules(src, package)
    graph: dict[str, dict[str, int]] = {}
    for name, path in modules.items():
        is_pkg = path.name == "__init__.py"
        here = name.split(".") if is_pkg else name.split(".")[:-1]
        edges: dict[str, int] = {}
        for node in sorted(_imports(ast.parse(path.read_text())), key=lambda n: n.lineno):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:
                    base = ".".join(here[: len(here) - node.level + 1] + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                           for a in node.names]  # fmt: skip
            for t in targets:
                if t in modules and t != name:
                    edges.setdefault(t, node.lineno)
        graph[name] = edges
    return graph


def layer_of(module: str, layers=LAYERS, package: str = PACKAGE) -> int | None:
    """The rank of ``module``'s layer in ``layers`` (0 at the bottom); None if none names it."""
    best: tuple[int, int] | None = None
    for rank, (_, names) in enumerate(layers):
        for name in names:
            inside = name != package and module.startswith(name + ".")
            if (module == name or inside) and (best is None or len(name) > best[1]):
                best = (rank, len(name))
    return None if best is None else best[0]


def upward_imports(graph: dict[str, dict[str, int]], layers=LAYERS, package=PACKAGE):
    """Importer -> {imported module of a higher layer: line}, over the modules with a layer."""
    out: dict[str, dict[str, int]] = {}
    for name, edges in graph.items():
        own = layer_of(name, layers, package)
        for target, line in edges.items():
            theirs = layer_of(target, layers, package)
            if own is not None and theirs is not None and theirs > own:
                out.setdefault(name, {})[target] = line
    return out


def _describe(upward, src: Path = SRC, layers=LAYERS, package=PACKAGE) -> list[str]:
    """One line per upward import: ``file:line importer (layer) imports target (layer)``."""
    modules = _modules(src, package)
    lines = []
    for name, targets in sorted(upward.items()):
        path = modules[name].relative_to(src)
        for target, line in sorted(targets.items()):
            own = layers[layer_of(name, layers, package)][0]
            theirs = layers[layer_of(target, layers, package)][0]
            lines.append(f"{path}:{line} {name} ({own}) imports {target} ({theirs})")
    return lines


def cycles(graph) -> list[list[str]]:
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


# -- solver.type ---------------------------------------------------------------------------------
def _literal_strings(node: ast.AST) -> set[str]:
    """The string constants of ``node``: itself, or the members of a tuple, list or set."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return {node.value}
    if isinstance(node, ast.Tuple | ast.List | ast.Set):
        return {s for e in node.elts for s in _literal_strings(e)}
    return set()


def solver_tags(src: Path = SRC, package: str = PACKAGE) -> set[str]:
    """The ``solver.type`` values: the ``type: Literal[...]`` of each member of the schema's
    ``Solver`` union."""
    tree = ast.parse((src / package / "schema.py").read_text())
    members: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "Solver" for t in node.targets
        ):
            members = {n.id for n in ast.walk(node.value) if isinstance(n, ast.Name)}
    tags = set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in members:
            for item in node.body:
                is_type = isinstance(item, ast.AnnAssign) and getattr(item.target, "id", "")
                if is_type == "type":
                    tags |= {s for n in ast.walk(item.annotation) for s in _literal_strings(n)}
    return tags


def _names_a_solver(node: ast.AST) -> bool:
    """Whether ``node`` reads like a solver's mapping: ``solver``, ``case.solver``,
    ``solver_spec`` ..."""
    name = node.id if isinstance(node, ast.Name) else getattr(node, "attr", "")
    return "solver" in name.lower()


def _is_solver_type(node: ast.AST) -> bool:
    return isinstance(node, ast.Attribute) and node.attr == "type" and _names_a_solver(node.value)


def _solver_classes(trees: dict[str, ast.Module], tags: set[str]) -> set[str]:
    """Classes that stand for one solver: the schema's members of the union (a class with
    ``type: Literal[tag]``) and the solver classes (a class with ``tag = "<tag>"``)."""
    out = set()
    for tree in trees.values():
        for node in ast.walk(tree):
            if not isinstance(node, ast.ClassDef):
                continue
            for item in node.body:
                if isinstance(item, ast.Assign) and any(
                    getattr(t, "id", "") == "tag" for t in item.targets
                ):
                    if _literal_strings(item.value) & tags:
                        out.add(node.name)
                if isinstance(item, ast.AnnAssign) and getattr(item.target, "id", "") == "type":
                    found = {s for n in ast.walk(item.annotation) for s in _literal_strings(n)}
                    if found and found <= tags:
                        out.add(node.name)
    return out


def _branches(tree: ast.Module, tags: set[str], classes: set[str]) -> list[int]:
    """Lines of ``tree`` that branch on which solver a case has."""
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
            typed = any(
                isinstance(o, ast.Attribute) and o.attr in ("type", "tag") for o in operands
            )
            named = any(_is_solver_type(o) for o in operands)
            tagged = any(_literal_strings(o) & tags for o in operands)
            a_class = any(isinstance(o, ast.Name) and o.id in classes for o in operands)
            if named or (typed and tagged) or (typed and a_class):
                lines.append(node.lineno)
        elif isinstance(node, ast.Match):
            subject = node.subject
            values = {
                s
                for case in node.cases
                for p in ast.walk(case.pattern)
                if isinstance(p, ast.MatchValue)
                for s in _literal_strings(p.value)
            }
            typed = isinstance(subject, ast.Attribute) and subject.attr in ("type", "tag")
            if _is_solver_type(subject) or (typed and values & tags):
                lines.append(node.lineno)
        elif isinstance(node, ast.Subscript) and _is_solver_type(node.slice):
            lines.append(node.lineno)  # a table keyed by the solver's type
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("isinstance", "issubclass")
            and len(node.args) == 2
        ):
            kinds = node.args[1]
            named = kinds.elts if isinstance(kinds, ast.Tuple) else [kinds]
            if any(isinstance(k, ast.Name) and k.id in classes for k in named):
                lines.append(node.lineno)
    return sorted(lines)


def solver_type_branches(src: Path = SRC, package: str = PACKAGE, owners=SOLVER_TYPE_OWNERS):
    """``file:line`` of every branch on the solver's type outside ``owners``: a comparison of
    ``solver.type`` (any object named like a solver), or of any ``.type`` / ``.tag`` with a
    solver's tag or class; a ``match`` on them; a table indexed by ``solver.type``; an
    ``isinstance`` / ``issubclass`` test against a solver's schema or solver class."""
    modules = _modules(src, package)
    trees = {name: ast.parse(path.read_text()) for name, path in modules.items()}
    tags = solver_tags(src, package)
    classes = _solver_classes(trees, tags)
    out = []
    for name, tree in trees.items():
        if name in owners:
            continue
        rel = modules[name].relative_to(src)
        out += [f"{rel}:{line}" for line in _branches(tree, tags, classes)]
    return out


# -- material.model ------------------------------------------------------------------------------
def _is_material_model(node: ast.AST) -> bool:
    """Whether ``node`` reads like a material's ``model``: ``case.material.model``,
    ``material.model``, ``m.model``, ``mat.model``, ``spec.model``."""
    if not (isinstance(node, ast.Attribute) and node.attr == "model"):
        return False
    value = node.value
    name = value.id if isinstance(value, ast.Name) else getattr(value, "attr", "")
    return "material" in name.lower() or name in ("m", "mat", "spec")


def _material_branches(tree: ast.Module, models: set[str]) -> list[int]:
    """Lines of ``tree`` that branch on which material a case has: a comparison of a
    material's ``model`` with a model's name, a ``match`` on it, a table indexed by it."""
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
            named = any(_is_material_model(o) for o in operands)
            if named and any(_literal_strings(o) & models for o in operands):
                lines.append(node.lineno)
        elif isinstance(node, ast.Match) and _is_material_model(node.subject):
            lines.append(node.lineno)
        elif isinstance(node, ast.Subscript) and _is_material_model(node.slice):
            lines.append(node.lineno)
    return sorted(lines)


def material_model_branches(
    src: Path = SRC, package: str = PACKAGE, owners=MATERIAL_MODEL_OWNERS, models=MATERIAL_MODELS
) -> list[str]:
    """``file:line`` of every branch on a case's ``material.model`` outside ``owners``."""
    out = []
    for name, path in _modules(src, package).items():
        if any(name == o or name.startswith(o + ".") for o in owners):
            continue
        rel = path.relative_to(src)
        out += [
            f"{rel}:{line}" for line in _material_branches(ast.parse(path.read_text()), models)
        ]
    return out


# -- parameters ----------------------------------------------------------------------------------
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


# -- the tree ------------------------------------------------------------------------------------
def test_the_checks_see_the_package():
    graph = import_graph()
    assert "perifrac.model" in graph["perifrac.run.driver"]
    # under TYPE_CHECKING only (solvers/explicit.py), and inside a function (reference/fem.py)
    assert "perifrac.model" in graph["perifrac.solvers.explicit"]
    assert "perifrac.solvers.linear" in graph["perifrac.reference.fem"]


def _documented_layers() -> list[tuple[str, tuple[str, ...]]]:
    """The table of docs/architecture.md's "Layers, bottom up", as :data:`LAYERS`."""
    text = DOCS.read_text()
    table = text[text.index("## Layers, bottom up") :].split("\n\n")[1]
    out = []
    for row in table.splitlines()[2:]:  # the header and its rule
        layer, modules = (c.strip() for c in row.strip("|").split("|")[:2])
        names = []
        for path in re.findall(r"`([\w/.]+)`", modules):
            name = path.removesuffix("/").removesuffix(".py").replace("/", ".")
            names.append(PACKAGE if name == "__init__" else f"{PACKAGE}.{name}")
        out.append((layer, tuple(names)))
    return out


def test_the_documented_layers_are_the_checked_ones():
    def rows(layers):
        return [(layer, sorted(names)) for layer, names in layers]

    assert rows(_documented_layers()) == rows(LAYERS)


def test_every_module_has_a_layer():
    assert [m for m in _modules() if layer_of(m) is None] == []


def test_no_module_imports_a_higher_layer():
    upward = upward_imports(import_graph())
    assert _describe({k: v for k, v in upward.items() if v}) == []


def test_no_import_cycle():
    """Within a layer too."""
    assert cycles(import_graph()) == []


def test_no_solver_type_branch_outside_the_schema_and_the_registry():
    assert solver_type_branches() == []


def test_no_material_model_branch_outside_the_schema_the_registry_and_the_factories():
    assert material_model_branches() == []


def test_the_solver_tags_are_read_from_the_schema():
    assert solver_tags() == {"explicit", "damped", "adr", "static"}


def test_no_function_over_the_parameter_limit():
    assert parameter_counts() == {}


# -- the checks on planted faults ----------------------------------------------------------------
def _package(root: Path, files: dict[str, str]) -> Path:
    """A package ``pkg`` under ``root`` with the given files (relative path -> source)."""
    for rel, text in {"pkg/__init__.py": "", **files}.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


#: a two-layer package for the planted faults
PLANTED_LAYERS = [("low", ("pkg.low", "pkg.peer")), ("high", ("pkg.high",))]


def test_a_planted_upward_import_is_caught(tmp_path):
    src = _package(
        tmp_path,
        {
            "pkg/high.py": "from pkg import low\n",
            # one inside a function, one under TYPE_CHECKING: both count
            "pkg/low.py": "def f():\n    from pkg.high import g\n",
            "pkg/peer.py": (
                "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import high\n"
            ),
        },
    )
    graph = import_graph(src, "pkg")
    upward = upward_imports(graph, PLANTED_LAYERS, "pkg")
    assert upward == {"pkg.low": {"pkg.high": 2}, "pkg.peer": {"pkg.high": 3}}
    assert _describe(upward, src, PLANTED_LAYERS, "pkg") == [
        "pkg/low.py:2 pkg.low (low) imports pkg.high (high)",
        "pkg/peer.py:3 pkg.peer (low) imports pkg.high (high)",
    ]


def test_a_planted_cycle_is_caught(tmp_path):
    src = _package(
        tmp_path,
        {
            "pkg/low.py": "from pkg import peer\n",
            "pkg/peer.py": "def f():\n    from . import low\n",
            "pkg/high.py": "import pkg.low\n",
        },
    )
    graph = import_graph(src, "pkg")
    assert upward_imports(graph, PLANTED_LAYERS, "pkg") == {}  # one layer: allowed, but
    assert cycles(graph) == [["pkg.low", "pkg.peer"]]


def test_cycles_are_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_a_planted_solver_type_branch_is_caught(tmp_path):
    schema = (
        "from typing import Annotated, Literal\n"
        "class Fast:\n"
        '    type: Literal["fast"]\n'
        "class Slow:\n"
        '    type: Literal["slow"]\n'
        "Solver = Annotated[Fast | Slow, 0]\n"
    )
    code = (
        "def f(case, spec, bc, node):\n"
        '    if case.solver.type == "fast":\n'  # 2: named a solver
        "        pass\n"
        '    if spec.type in ("slow", "x"):\n'  # 4: a solver's tag
        "        pass\n"
        "    match spec.type:\n"  # 6: a match on a tag
        '        case "fast":\n'
        "            pass\n"
        "    table = {}[case.solver.type]\n"  # 9: a table keyed by it
        "    if isinstance(spec, Slow):\n"  # 10: a solver's class
        "        pass\n"
        '    if bc.type == "force" or node.tag == spec:\n'  # not a solver's
        "        pass\n"
        "    return dict(solver=case.solver.type), table\n"  # a label, not a branch
    )
    src = _package(tmp_path, {"pkg/schema.py": schema, "pkg/use.py": code})
    assert solver_tags(src, "pkg") == {"fast", "slow"}
    found = solver_type_branches(src, "pkg", owners=("pkg.schema",))
    assert found == [f"pkg/use.py:{n}" for n in (2, 4, 6, 9, 10)]


def test_a_planted_material_model_branch_is_caught(tmp_path):
    code = (
        "def f(case, m, p, mats):\n"
        '    if case.material.model == "lps":\n'  # 2: the case's material
        "        pass\n"
        '    if m.model != "bond":\n'  # 4: a material mapping
        "        pass\n"
        "    match case.material.model:\n"  # 6: a match on it
        '        case "bond":\n'
        "            pass\n"
        "    law = mats[case.material.model]\n"  # 9: a table keyed by it
        '    if p.model == "lps" or case.material.youngs_modulus == 1.0:\n'  # not a material's
        "        pass\n"
        "    return law\n"
    )
    src = _package(tmp_path, {"pkg/use.py": code, "pkg/registry.py": code})
    found = material_model_branches(src, "pkg", owners=("pkg.registry",))
    assert found == [f"pkg/use.py:{n}" for n in (2, 4, 6, 9)]
