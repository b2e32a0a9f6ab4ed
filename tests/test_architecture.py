"""The import rules of docs/architecture.md, read from the source: no module imports another that
imports it back (at any depth, function-level imports included), and the commands' packages
(bench, web, grid) depend on the core, never on each other's command modules."""
import ast
from pathlib import Path

import planarmp

ROOT = Path(planarmp.__file__).resolve().parent


def _module(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports() -> dict[str, set[str]]:
    """module -> the planarmp modules it imports (anywhere in its body)."""
    mods = {_module(p): p for p in ROOT.rglob("*.py")}
    out = {}
    for name, path in mods.items():
        pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        deps = set()
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):  # typing-only imports are no dependency
            if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
                node.body = []
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                for alias in node.names:
                    full = f"{base}.{alias.name}"
                    deps.add(full if full in mods else base)
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names}
        out[name] = {d for d in deps if d in mods and d != name}
    return out


def test_no_import_cycles():
    graph = _imports()
    # packages' __init__ re-export their submodules: count a dependency on a submodule only
    edges = {m: {d for d in ds if not (m.startswith(d + ".") or d.startswith(m + ".") and m in ("planarmp",))}
             for m, ds in graph.items()}
    cycles = []

    def visit(m, stack, seen):
        for d in edges.get(m, ()):
            if d in stack:
                cycles.append(stack[stack.index(d):] + [d])
            elif d not in seen:
                seen.add(d)
                visit(d, stack + [d], seen)
    for m in edges:
        visit(m, [m], {m})
    # a package __init__ importing its own submodule is not a cycle of modules
    real = [c for c in cycles if not any(a.startswith(b + ".") or b.startswith(a + ".") for a, b in zip(c, c[1:]))]
    assert not real, sorted({" -> ".join(c) for c in real})[:10]


def test_command_packages_depend_on_the_core_not_on_each_other():
    graph = _imports()
    for m, deps in graph.items():
        if m.startswith("planarmp.web"):
            assert not any(d in ("planarmp.bench.cli", "planarmp.grid.cli") or d.startswith("planarmp.cli")
                           for d in deps), (m, deps)
        if m.startswith("planarmp.grid"):
            assert not any(d.startswith(("planarmp.planners", "planarmp.bench", "planarmp.web")) for d in deps), m
        if m.startswith("planarmp.bench"):
            assert not any(d.startswith(("planarmp.web", "planarmp.grid")) for d in deps), m
        if m.startswith(("planarmp.validity", "planarmp.spaces", "planarmp.geometry", "planarmp.scenario.polygons",
                         "planarmp.fields", "planarmp.jit")):
            assert not any(d.startswith(("planarmp.planners", "planarmp.bench", "planarmp.web", "planarmp.cli",
                                         "planarmp.trajectory")) for d in deps), m
        if m.startswith(("planarmp.jit.target", "planarmp.jit.compiled", "planarmp.geometry")):
            # the bottom of the house: numba's target and cache, the numpy geometry
            assert not any(d.startswith(("planarmp.spaces", "planarmp.validity", "planarmp.scenario", "planarmp.fields"))
                           for d in deps), (m, deps)
        if m.startswith(("planarmp.spaces", "planarmp.validity")):
            assert not any(d.startswith("planarmp.scenario") and d != "planarmp.scenario.polygons" for d in deps), \
                (m, deps)


def test_the_top_level_holds_few_modules_and_every_other_in_a_package_named_for_its_job():
    top = sorted(p.stem for p in ROOT.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(top) <= 8, top
    packages = sorted(p.name for p in ROOT.iterdir() if (p / "__init__.py").exists())
    assert {"jit", "scenario", "fields", "cli", "spaces", "validity", "planners"} <= set(packages), packages
