"""The docs: their Python examples run as written and their links point at files that exist.

The build itself (``mkdocs build --strict``: the API reference from the docstrings, warnings as
errors) is run by ``.ci/run`` after the tests, not here.
"""

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if "_ext" not in p.parts)
_LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def _blocks(page: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.DOTALL)


def _nav_pages(entries) -> set[Path]:
    """Every page of a MkDocs ``nav`` (a list of ``{title: page or list}``)."""
    pages: set[Path] = set()
    for entry in entries:
        for value in entry.values():
            pages |= _nav_pages(value) if isinstance(value, list) else {DOCS / value}
    return pages


def test_every_page_is_in_the_nav():
    yaml = pytest.importorskip("yaml")
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    assert PAGES
    assert set(PAGES) == _nav_pages(nav)


@pytest.mark.parametrize("page", [p for p in PAGES if _blocks(p)], ids=lambda p: p.stem)
def test_page_examples_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples may write files
    namespace: dict = {}
    for code in _blocks(page):
        exec(compile(code, str(page), "exec"), namespace)


@pytest.mark.parametrize("page", [ROOT / "README.md", *PAGES], ids=lambda p: p.stem)
def test_relative_links_exist(page):
    for target in _LINK.findall(page.read_text()):
        if "://" in target:
            continue
        assert (page.parent / target).exists(), f"{page.name}: broken link {target}"


def test_readme_points_at_the_docs_not_at_design_notes():
    readme = (ROOT / "README.md").read_text()
    assert "DESIGN.md" not in readme and "../shared" not in readme
    assert "docs/index.md" in readme


def _extension():
    spec = importlib.util.spec_from_file_location(
        "rst_to_markdown", DOCS / "_ext" / "rst_to_markdown.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_roles_become_optional_autorefs():
    pytest.importorskip("griffe")
    rewrite = _extension().rewrite
    out = rewrite(":func:`load_config` and :data:`~bento_gym.signals.SIGNALS`", "bento_gym.x")
    assert out == (
        '<autoref identifier="bento_gym.x.load_config" optional><code>load_config</code></autoref>'
        ' and <autoref identifier="bento_gym.signals.SIGNALS" optional><code>SIGNALS</code>'
        "</autoref>"
    )
    assert 'identifier="bento_gym.bench.workloads"' in rewrite(
        ":mod:`.workloads`", "bento_gym.bench.t"
    )


def test_simple_tables_become_markdown_tables():
    pytest.importorskip("griffe")
    text = "\n".join(
        [
            "Intro.",
            "",
            "====  =========",
            "key   meaning",
            "====  =========",
            "a     first",
            "      continued",
            "b     x | y",
            "====  =========",
            "After.",
        ]
    )
    lines = _extension().tables(text).split("\n")
    assert lines[:2] == ["Intro.", ""]
    table = [line for line in lines if line.startswith("|")]
    assert table == ["| key | meaning |", "|---|---|", "| a | first continued |", "| b | x \\| y |"]
    assert lines[-1] == "After."
