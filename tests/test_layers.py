"""The layer rules of docs/architecture.md, read from every import in the package
(function-local ones too): a package may import only the packages its row allows."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src" / "rockblast"

BASE = {"errors", "units"}
# package -> the rockblast packages it may import (besides itself)
ALLOWED = {
    "errors": set(),
    "units": {"errors"},
    "materials": BASE,
    "empirical": BASE,
    "ballistics": BASE,
    "dem": BASE | {"materials"},  # the bonded rock's unit (materials.bonded), as SPH and FEM
    "design": BASE | {"materials", "ballistics", "empirical"},
    "io": BASE,
    "sph": BASE | {"materials"},
    "fem": BASE | {"materials"},  # SPH and FEM share the material table, not each other
    "simulation": BASE | {"materials", "sph", "fem"},
    "run": BASE | {"io"},
    "assembly": BASE | {"design", "materials", "empirical", "sph", "fem", "simulation", "dem"},
    "analysis": BASE | {"ballistics", "empirical", "materials", "dem"},
    "verification": BASE
    | {"materials", "empirical", "analysis", "assembly", "sph", "fem", "simulation", "run"},
    "report": BASE | {"analysis", "ballistics", "empirical", "io"},
    "blast": BASE
    | {
        "design",
        "assembly",
        "sph",
        "fem",
        "simulation",
        "run",
        "analysis",
        "io",
        "report",
        "empirical",
        "ballistics",
    },
    "study": BASE | {"design", "materials", "blast", "analysis", "io", "report"},
    "cli": BASE
    | {"design", "materials", "ballistics", "empirical", "io", "run", "blast", "study", "report"},
    "__main__": {"cli"},
    "__init__": {"io"},  # rockblast.open_run (io.results), imported lazily
}


def _package(path: Path) -> str:
    rel = path.relative_to(ROOT).parts
    return rel[0].removesuffix(".py")


def _imports(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module
        elif isinstance(node, ast.ImportFrom) and node.level > 0:
            yield node.lineno, "<relative>"


def test_every_import_follows_the_layer_rules():
    bad = []
    for f in sorted(ROOT.rglob("*.py")):
        pkg = _package(f)
        assert pkg in ALLOWED, f"{f}: package {pkg!r} has no row in the layer table"
        for line, mod in _imports(f):
            if mod == "<relative>":
                bad.append(f"{f.relative_to(ROOT)}:{line} relative import")
                continue
            parts = mod.split(".")
            if parts[0] != "rockblast" or len(parts) < 2 or parts[1] == pkg:
                continue
            if parts[1] not in ALLOWED[pkg]:
                bad.append(f"{f.relative_to(ROOT)}:{line} {pkg} -> {parts[1]}")
    assert not bad, "imports against the layers:\n" + "\n".join(bad)


def test_the_rules_themselves_have_no_cycle():
    seen, done = set(), set()

    def visit(p, path):
        assert p not in seen or p in done, "cycle: " + " -> ".join(path + [p])
        if p in done:
            return
        seen.add(p)
        for q in ALLOWED.get(p, ()):
            visit(q, path + [p])
        done.add(p)

    for p in ALLOWED:
        visit(p, [])


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def test_no_import_circles_between_modules():
    """No module reaches itself through imports (function-local ones included: a lazy
    import that closes a circle only hides it). Package ``__init__`` re-exports are not
    edges of their own modules."""
    files = {_module_name(f): f for f in ROOT.rglob("*.py")}
    graph = {}
    for mod, f in files.items():
        deps = set()
        for _line, m in _imports(f):
            while m and m not in files:
                m = m.rpartition(".")[0]
            if (
                m
                and m != mod
                and not f.name == "__init__.py"
                and not (files[m].name == "__init__.py")
            ):
                deps.add(m)
        graph[mod] = deps
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = 1
        for d in graph.get(m, ()):
            if state.get(d) == 1:
                cycles.append(" -> ".join(stack[stack.index(d) :] + [d]))
            elif d not in state:
                visit(d, stack + [d])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [m])
    assert not cycles, "import circles:\n" + "\n".join(cycles)
