"""The project's import graph between its layers, from the source (`ast`): import statements
and imports by a constant string (`importlib.import_module("pkg.mod")`, `__import__`).

    python scripts/import_graph.py [ROOT]        # edges, cycles, and arrows that point outward

Layers, inner to outer: perception | evaluation, sim | datamodules (they read sim's physics labels) |
models | graspkit (plumbing) | graspkit.tasks | CLIs (train.py, predict.py, export.py, simulate.py,
the `graspkit` command graspkit/cli.py, scripts/, benchmarks/). An arrow may point only inward (to a lower layer or
within the same package): nothing imports a CLI, scripts/ or benchmarks/ (they are not packaged).
The registry finds the tasks by folder (a computed name), which is not an arrow. The library's
facade (`graspkit/sim.py`, what users import) sits beside the CLIs: it may import anything, nothing
imports it. Cycles are checked twice: between layers, and between modules (every import counted,
also one inside a function, and also inside a package). Exit code 1 when a cycle or an outward
arrow exists. tests/test_layers.py runs it.
"""

from __future__ import annotations

import ast
import sys
from collections import Counter, defaultdict
from pathlib import Path

PACKAGES = ("perception", "evaluation", "datamodules", "sim", "models", "graspkit")
LAYER = {"perception": 0, "evaluation": 1, "sim": 1, "datamodules": 2, "models": 3, "graspkit": 4, "graspkit.tasks": 5,
         "cli": 6}
SKIP = (".venv", "tests", "logs", ".git", "notebooks", ".cache")

CLI_MODULES = ("graspkit/cli.py", "graspkit/__main__.py")  # the `graspkit` command: a CLI inside the package
FACADES = ("graspkit/sim.py",)  # the library's entry points: an outer layer that users import


def node_of(path: Path, root: Path) -> str | None:
    rel = path.relative_to(root)
    top = rel.parts[0]
    if rel.as_posix() in CLI_MODULES + FACADES:
        return "cli"
    if top in PACKAGES:
        return "graspkit.tasks" if rel.parts[:2] == ("graspkit", "tasks") else top
    if top in ("scripts", "benchmarks") or (len(rel.parts) == 1 and rel.suffix == ".py"):
        return "cli"
    return None


def target_of(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] in ("scripts", "benchmarks") or module.replace(".", "/") + ".py" in CLI_MODULES + FACADES:
        return "cli"
    if parts[0] not in PACKAGES:
        return None
    return "graspkit.tasks" if parts[:2] == ["graspkit", "tasks"] else parts[0]


def edges(root: Path) -> Counter:
    found = Counter()
    for path in sorted(root.rglob("*.py")):
        if any(part in SKIP for part in path.relative_to(root).parts):
            continue
        src = node_of(path, root)
        if src is None:
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Call) and string_import(node):
                names = [node.args[0].value]
            for name in names:
                dst = target_of(name)
                if dst is not None and dst != src:
                    found[(src, dst)] += 1
    return found


def string_import(call: ast.Call) -> bool:
    """import_module("a.b") / importlib.import_module("a.b") / __import__("a.b") with a constant name."""
    f = call.func
    name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else None
    return (name in ("import_module", "__import__") and bool(call.args) and isinstance(call.args[0], ast.Constant)
            and isinstance(call.args[0].value, str))


def cycles(found: Counter) -> list[list[str]]:
    graph = defaultdict(set)
    for a, b in found:
        graph[a].add(b)
    out, seen = [], set()

    def visit(node, stack):
        for nxt in sorted(graph[node]):
            if nxt in stack:
                cycle = stack[stack.index(nxt):] + [nxt]
                key = frozenset(cycle)
                if key not in seen:
                    seen.add(key)
                    out.append(cycle)
            else:
                visit(nxt, stack + [nxt])

    for start in sorted(graph):
        visit(start, [start])
    return out


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_edges(root: Path) -> dict[str, set[str]]:
    """module -> the project modules it imports (every import statement, at any depth; `from a import b`
    points at a.b where that is a module, else at a; a relative import is resolved)."""
    files = {}
    for path in sorted(root.rglob("*.py")):
        if not any(part in SKIP for part in path.relative_to(root).parts):
            files[module_name(path, root)] = path
    graph = defaultdict(set)

    def known(name: str) -> str | None:
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or None

    for mod, path in files.items():
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [known(a.name) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in files else known(base) for a in node.names]
            elif isinstance(node, ast.Call) and string_import(node):
                targets = [known(node.args[0].value)]
            graph[mod] |= {t for t in targets if t and t != mod}
    return graph


def module_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan), each sorted: every import cycle."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def outward(found: Counter) -> list[tuple[str, str]]:
    """Arrows to the same or an outer layer (between packages)."""
    return sorted((a, b) for a, b in found if LAYER[b] >= LAYER[a])


def main(root: str = ".") -> int:
    root = Path(root).resolve()
    found = edges(root)
    print("imports between layers (count of import statements):")
    for (a, b), n in sorted(found.items(), key=lambda kv: (LAYER[kv[0][0]], kv[0])):
        print(f"  {a:15s} -> {b:15s} {n}")
    cyc, bad = cycles(found), outward(found)
    mods = module_cycles(module_edges(root))
    print("cycles:", "none" if not cyc else "; ".join(" -> ".join(c) for c in cyc))
    print("module cycles:", "none" if not mods else "; ".join(" <-> ".join(c) for c in mods))
    print("outward arrows:", "none" if not bad else ", ".join(f"{a} -> {b}" for a, b in bad))
    return 1 if cyc or bad or mods else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
