"""The documentation site: every page is in the navigation, every builder and importer
has a page, the API reference and the gallery are configured (CI builds the site with
``mkdocs build --strict``, see .ci/run)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")


def _nav_pages() -> set[str]:
    return set(re.findall(r":\s*([\w/.-]+\.md)\s*$", CONFIG, re.M))


def test_every_page_is_in_the_navigation():
    pages = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md")
             if "gallery" not in p.parts and "paper" not in p.parts}
    assert pages <= _nav_pages(), f"pages missing from mkdocs.yml nav: {pages - _nav_pages()}"
    for page in _nav_pages():
        assert (ROOT / "docs" / page).is_file(), page


def test_builders_and_importers_have_a_page_each():
    for name in ("multibody", "chains", "contacts", "planar_platform", "stewart", "grasp",
                 "grasping"):
        assert f"builders/{name}.md" in _nav_pages()
    for name in ("urdf", "mjcf", "pinocchio"):
        assert f"importers/{name}.md" in _nav_pages()
        text = (ROOT / "docs" / "importers" / f"{name}.md").read_text(encoding="utf-8")
        assert f"::: manipulability.importers.{name}" in text


def test_api_reference_and_gallery_are_configured():
    assert "mkdocstrings" in CONFIG and "gallery:" in CONFIG and "strict: true" in CONFIG
    assert "examples_dirs: examples" in CONFIG
    assert (ROOT / "examples" / "README.md").is_file()
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "mkdocs build --strict" in ci


def test_project_basics_exist_and_readme_links_the_paper_output():
    cff = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert "cff-version" in cff and "preferred-citation" in cff and "type: software" in cff
    assert "## Unreleased" in (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for link in re.findall(r"\((docs/paper/[^)]*)\)", readme):
        assert (ROOT / link).exists(), link
    assert "docs/paper/table.md" in readme
