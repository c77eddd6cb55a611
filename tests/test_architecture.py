"""The package's shape: rooms in layers, no import cycles.

The layer contract lives in pyproject.toml ([tool.importlinter]); here it is
run, and the module-level import graph (what runs at import time) is
checked for cycles from the source with ``ast`` (independent of
import-linter). The contract's only ignored imports are the lazy
conveniences of :class:`halfcar.SimulationResult` and
:class:`halfcar.SweepResult` (metrics, plots, files, tables).
"""

import ast
from pathlib import Path

from importlinter.cli import lint_imports

PACKAGE = Path(__file__).resolve().parents[1] / "halfcar"


def module_name(path):
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_level_imports(path, modules):
    """The halfcar modules a file imports when it is imported (imports in
    function bodies excluded: they run only when called). ``from pkg import
    sub`` of a submodule counts as importing ``pkg.sub`` alone."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("halfcar"))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([node.module] if node.module else []))
            if base.startswith("halfcar"):
                subs = {f"{base}.{a.name}" for a in node.names} & modules
                out.update(subs)
                if len(subs) < len(node.names):
                    out.add(base)
    return out


def import_graph():
    files = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: {m for m in module_level_imports(p, set(files)) if m in files and m != name}
            for name, p in files.items()}


def find_cycle(graph):
    """One cycle of ``graph`` as a list of nodes, or None."""
    colour, stack = {}, []

    def visit(node):
        colour[node] = "grey"
        stack.append(node)
        for nxt in sorted(graph[node]):
            if colour.get(nxt) == "grey":
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in colour:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        colour[node] = "black"
        return None

    for node in sorted(graph):
        if node not in colour:
            found = visit(node)
            if found:
                return found
    return None


def test_the_layer_contract_is_kept():
    assert lint_imports() == 0


def test_no_module_level_import_cycle():
    graph = import_graph()
    assert len(graph) > 40  # the whole package was read
    assert find_cycle(graph) is None, " -> ".join(find_cycle(graph))


def test_the_cycle_finder_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_room_imports_the_top_level_package():
    # ``from halfcar import x`` inside the package would import every room.
    for name, imports in import_graph().items():
        if name.count(".") >= 1 and not name.startswith("halfcar._"):
            assert "halfcar" not in imports, name


def test_the_kernels_import_nothing_above_them():
    for name, imports in import_graph().items():
        if name.startswith("halfcar.core"):
            assert all(m.startswith("halfcar.core") for m in imports), (name, imports)
