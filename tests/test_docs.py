"""The docs and the code agree: every ```python block in docs/*.md runs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
BLOCK = re.compile(r"```python\n(.*?)```", re.S)
#: Optional dependencies a page's code blocks use (skipped with that reason without).
_NEEDS = {"importers.md": ("mujoco", "pinocchio")}


def _pages():
    return sorted(p for p in DOCS.glob("*.md") if BLOCK.search(p.read_text()))


@pytest.mark.parametrize("page", _pages(), ids=lambda p: p.name)
def test_code_blocks_run(page):
    for module in _NEEDS.get(page.name, ()):
        pytest.importorskip(module, reason=f"{page.name} runs {module}")
    namespace: dict = {}
    for block in BLOCK.findall(page.read_text()):
        exec(compile(block, str(page), "exec"), namespace)


def test_conventions_page_is_checked():
    assert DOCS / "conventions.md" in _pages()
