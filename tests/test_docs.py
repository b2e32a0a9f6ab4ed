"""The README and the docs link only to files that exist in the repository."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_relative_link_resolves_inside_the_repository():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    assert len(pages) >= 8
    broken = []
    for page in pages:
        for link in re.findall(r"\]\(([^)#\s]+)\)", page.read_text()):
            if link.startswith(("http://", "https://")):
                continue
            target = (page.parent / link).resolve()
            if not target.exists() or ROOT not in target.parents:
                broken.append(f"{page.relative_to(ROOT)} -> {link}")
    assert not broken, broken
    assert "../shared" not in (ROOT / "README.md").read_text()


def test_the_examples_name_only_what_planarmp_has():
    """`make demo` runs the examples; every planarmp name they import, and every attribute they
    read from an imported planarmp module, exists (an API that moved breaks the demo, which no
    other test runs)."""
    import ast
    import importlib
    import inspect
    missing = []
    for script in sorted((ROOT / "examples").glob("*.py")):
        tree = ast.parse(script.read_text())
        modules = {}  # local name -> planarmp module
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("planarmp"):
                mod = importlib.import_module(node.module)
                for alias in node.names:
                    try:  # a name of the module, or a submodule
                        value = (getattr(mod, alias.name) if hasattr(mod, alias.name)
                                 else importlib.import_module(f"{node.module}.{alias.name}"))
                    except ImportError:
                        missing.append(f"{script.name}: {node.module}.{alias.name}")
                        continue
                    if inspect.ismodule(value):
                        modules[alias.asname or alias.name] = value
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("planarmp"):
                        modules[alias.asname or alias.name] = importlib.import_module(alias.name)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in modules:
                if not hasattr(modules[node.value.id], node.attr):
                    missing.append(f"{script.name}:{node.lineno}: {node.value.id}.{node.attr}")
    assert not missing, missing
