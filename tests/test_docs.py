"""The docs site: it builds with --strict (no broken link, no docstring the reference cannot read), every page is
in its navigation, the API reference shows every public name, and the README stays a short front page."""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site as `mkdocs build --strict` writes it (a warning fails the build)."""
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300, check=False,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert done.returncode == 0, done.stderr[-4000:]
    return out


def nav_pages(entries) -> list[str]:
    """Every page of mkdocs.yml's nav (nested sections flattened)."""
    pages: list[str] = []
    for entry in entries:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        pages += nav_pages(value) if isinstance(value, list) else [value]
    return pages


def test_the_site_builds_strict_and_every_page_is_in_its_navigation(site):
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    listed = set(nav_pages(config["nav"]))
    pages = {str(page.relative_to(DOCS)) for page in DOCS.rglob("*.md")}
    assert pages - listed == set(), "pages not in mkdocs.yml's nav"
    assert listed - pages == set(), "nav entries with no page"
    assert (site / "index.html").is_file() and (site / "reference" / "geometry" / "index.html").is_file()


def public_names(module_name: str) -> list[str]:
    """A module's public names: its ``__all__``, else what it defines itself (not what it imports)."""
    module = importlib.import_module(module_name)
    names = getattr(module, "__all__", None)
    if names is not None:
        return list(names)
    return [name for name, value in vars(module).items()
            if not name.startswith("_") and getattr(value, "__module__", None) == module_name]


def test_the_api_reference_shows_every_public_name(site):
    """Each module a reference page documents (`::: module`) has every public name on that page (an anchor
    ending in the name: a package's names may be documented in the module that defines them)."""
    missing = []
    for page in sorted((DOCS / "reference").glob("*.md")):
        if page.stem == "index":
            continue
        html = (site / "reference" / page.stem / "index.html").read_text(encoding="utf-8")
        anchors = set(re.findall(r'id="(vs_lines[\w.]*)"', html))
        modules = re.findall(r"^::: (\S+)", page.read_text(encoding="utf-8"), re.MULTILINE)
        assert modules, page
        for module in modules:
            for name in public_names(module):
                if not any(anchor == f"{module}.{name}" or anchor.endswith(f".{name}") for anchor in anchors):
                    missing.append(f"{page.name}: {module}.{name}")
    assert missing == []


def test_every_package_of_vs_lines_has_a_reference_page():
    """No room is left out of the reference: every subpackage is documented on some page."""
    documented = set()
    for page in (DOCS / "reference").glob("*.md"):
        documented |= {m.split(".")[1] for m in re.findall(r"^::: (vs_lines\.\w+)", page.read_text(encoding="utf-8"),
                                                             re.MULTILINE)}
    rooms = {path.parent.name for path in (ROOT / "vs_lines").glob("*/__init__.py")}
    assert rooms - documented == set()


def test_the_readme_is_a_short_front_page():
    """At most 300 lines, with the two-command quick start and a link to the docs."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 300
    assert "## Quick start" in text and "](docs/cli.md)" in text and "](docs/reference/index.md)" in text
