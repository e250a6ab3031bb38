"""The package's shape, enforced (issue 11 part 5; docs/architecture.md "Layers").

Walks every module under ``workbench/`` with ``ast`` (nothing is imported), builds the module
import graph and fails on

- an import cycle among the package's modules,
- a module importing a module of a higher layer (the layer table below, ``core`` = 0),
- a module over 500 lines (except the explicit "being split" list below),
- an import inside a function, except an optional heavy dependency (``HEAVY_DEPS``) or the
  CLI's lazy command loading and the public API's lazy names (``LAZY_LOADERS``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "workbench"

LAYERS: dict[str, int] = {
    "core": 0,
    "model": 1, "rider": 1, "course": 1, "environment": 1, "recordings": 1,
    "components": 2, "reduced": 2,
    "plant": 3,
    "loads": 4,
    "linearisation": 5,
    "control": 6,
    "scenario": 7,
    "experiments": 8, "rides": 8,
    "plots": 9,
    "cli": 10, "gui": 10,
    "__init__": 11, "__main__": 11,
}
"""Layer of each top-level package (or top-level module) of ``workbench``: a module may import
its own layer or lower ones, never higher (docs/architecture.md, "Layers")."""

MAX_LINES = 500

BEING_SPLIT = {
    # owned by other developers right now; remove each entry when its split lands
}
"""Modules allowed over ``MAX_LINES`` only while another developer splits them."""

HEAVY_DEPS = ("matplotlib", "casadi", "numba", "dask", "distributed", "playwright", "tqdm",
              "dartpy", "viser", "SALib", "pyarrow", "gpxpy", "fitdecode", "scipy.optimize",
              "scipy.interpolate")
"""Heavy or optional third-party packages (or subpackages: scipy.optimize and
scipy.interpolate, which imports it, were half of ``workbench eigen``'s start). A function
may import one (or a package module whose module-level imports pull one in) when the
importing module does not pull it in already, so that importing the module, and starting
the CLI, stays cheap."""

LAZY_LOADERS = {
    "workbench/cli/main.py",  # loads only the chosen command's module
    "workbench/__init__.py",  # the public API resolves its names on first use
}
"""Modules whose in-function imports of the package are the lazy loading itself."""

IN_FUNCTION_IMPORTS_WHILE_REWORKED = {
}


def module_name(path: Path) -> str:
    """``workbench/plant/plant.py`` -> ``workbench.plant.plant`` (packages by their __init__)."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    """Every module of the package by dotted name."""
    return {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def resolve(node: ast.ImportFrom | ast.Import, name: str, is_package: bool) -> list[str]:
    """Absolute module names an import statement in module ``name`` refers to."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    if node.level:
        base = name.split(".") if is_package else name.split(".")[:-1]
        base = base[:len(base) - (node.level - 1)]
        prefix = ".".join(base + ([node.module] if node.module else []))
    else:
        prefix = node.module or ""
    # ``from . import x`` may name a submodule; ``from .a import f`` names module ``a``
    return [prefix] + [f"{prefix}.{alias.name}" for alias in node.names]


def layer_of(name: str) -> int:
    """Layer of a ``workbench.*`` module."""
    parts = name.split(".")
    return LAYERS["__init__"] if len(parts) == 1 else LAYERS[parts[1]]


def is_heavy(package: str) -> bool:
    """``package`` (``scipy.optimize``, ``matplotlib``) is, or is inside, a heavy dependency."""
    return any(package == heavy or package.startswith(heavy + ".") for heavy in HEAVY_DEPS)


def type_checking_imports(tree: ast.Module) -> set[int]:
    """Ids of the import nodes under ``if TYPE_CHECKING:`` (never run; annotations only)."""
    guarded = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING",
                                                                    "typing.TYPE_CHECKING"):
            guarded |= {id(n) for n in ast.walk(node)
                        if isinstance(n, (ast.Import, ast.ImportFrom))}
    return guarded


class Scan:
    """The import graph, in-function imports and sizes of the package, read once."""

    def __init__(self) -> None:
        self.paths = modules()
        self.graph: dict[str, set[str]] = {name: set() for name in self.paths}
        self.external: dict[str, set[str]] = {name: set() for name in self.paths}
        self.lines: dict[str, int] = {}
        lazy: list[tuple[str, ast.stmt, list[str], str]] = []
        for name, path in self.paths.items():
            source = path.read_text()
            self.lines[name] = len(source.splitlines())
            tree = ast.parse(source)
            is_package = path.name == "__init__.py"
            nested = {id(n) for f in ast.walk(tree)
                      if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
                      for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))}
            guarded = type_checking_imports(tree)
            for node in ast.walk(tree):
                if not isinstance(node, (ast.Import, ast.ImportFrom)) or id(node) in guarded:
                    continue
                if isinstance(node, ast.ImportFrom) and node.module == "__future__":
                    continue
                names = resolve(node, name, is_package)
                targets = [t for t in names if t in self.paths and t != name]
                top = names[0] if names[0].startswith(HEAVY_DEPS) else names[0].split(".")[0]
                if id(node) in nested:
                    lazy.append((name, node, targets, top))
                elif targets:
                    self.graph[name].update(targets)
                elif top != "workbench":
                    self.external[name].add(top)
        self.pulls = {name: self.closure(name) for name in self.paths}
        self.lazy_edges = {(name, t) for name, _, targets, _ in lazy for t in targets}
        self.inner = [self.describe(name, node) for name, node, targets, top in lazy
                      if not self.lazy_import_allowed(name, targets, top)]

    def closure(self, name: str) -> set[str]:
        """Third-party packages importing module ``name`` pulls in (module-level imports)."""
        seen, todo, found = {name}, [name], set()
        while todo:
            module = todo.pop()
            found |= self.external[module]
            for target in self.graph[module] - seen:
                seen.add(target)
                todo.append(target)
        return found

    def lazy_import_allowed(self, name: str, targets: list[str], top: str) -> bool:
        """An in-function import is allowed in a lazy loader, or when it defers a heavy
        dependency the importing module does not already pull in."""
        relative = str(self.paths[name].relative_to(PACKAGE.parent))
        if relative in IN_FUNCTION_IMPORTS_WHILE_REWORKED or (
                targets and relative in LAZY_LOADERS):
            return True
        deferred = set().union(*(self.pulls[t] for t in targets)) if targets else {top}
        return bool({d for d in deferred if is_heavy(d)} - self.pulls[name])

    def describe(self, name: str, node: ast.stmt) -> str:
        return f"{self.paths[name].relative_to(PACKAGE.parent)}:{node.lineno} {ast.unparse(node)}"

    def cycles(self) -> list[list[str]]:
        """Strongly connected components of more than one module (Tarjan)."""
        index: dict[str, int] = {}
        low: dict[str, int] = {}
        stack: list[str] = []
        on_stack: set[str] = set()
        found: list[list[str]] = []

        def visit(v: str) -> None:
            index[v] = low[v] = len(index)
            stack.append(v)
            on_stack.add(v)
            for w in sorted(self.graph[v]):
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
                    found.append(sorted(component))

        for v in sorted(self.graph):
            if v not in index:
                visit(v)
        return found


@pytest.fixture(scope="module")
def scan() -> Scan:
    return Scan()


def test_every_package_has_a_layer(scan: Scan) -> None:
    """A new top-level package must be given its place in the layer table."""
    tops = {name.split(".")[1] for name in scan.paths if "." in name}
    assert tops <= set(LAYERS), sorted(tops - set(LAYERS))


def test_no_import_cycle(scan: Scan) -> None:
    """The module import graph (module-level imports) is acyclic."""
    assert scan.cycles() == []


def test_no_import_of_a_higher_layer(scan: Scan) -> None:
    """A module imports modules of its own layer or lower ones (docs/architecture.md), at module
    level or inside a function."""
    edges = {(a, b) for a, targets in scan.graph.items() for b in targets} | scan.lazy_edges
    upward = [f"{a} (layer {layer_of(a)}) imports {b} (layer {layer_of(b)})"
              for a, b in sorted(edges) if layer_of(b) > layer_of(a)]
    assert upward == []


def test_no_module_over_500_lines(scan: Scan) -> None:
    """One job a module: at most 500 lines, except the modules being split right now."""
    big = {str(scan.paths[name].relative_to(PACKAGE.parent)): n
           for name, n in scan.lines.items() if n > MAX_LINES}
    assert {path: n for path, n in big.items() if path not in BEING_SPLIT} == {}


def test_being_split_list_is_current(scan: Scan) -> None:
    """An entry leaves the allow-list once its module is split (or gone)."""
    sizes = {str(path.relative_to(PACKAGE.parent)): scan.lines[name]
             for name, path in scan.paths.items()}
    stale = [path for path in BEING_SPLIT if sizes.get(path, 0) <= MAX_LINES]
    assert stale == []


def test_no_import_inside_a_function(scan: Scan) -> None:
    """Imports at module level, except optional heavy dependencies and the lazy loaders."""
    assert scan.inner == []


def test_the_scan_sees_known_edges(scan: Scan) -> None:
    """The walker is not vacuous: edges known from the source are in the graph."""
    assert "workbench.core.errors" in scan.graph["workbench.cli.main"]
    assert "workbench.model.benchmark" in scan.graph["workbench.model.files"]
    assert len(scan.paths) > 100
