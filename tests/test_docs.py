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
