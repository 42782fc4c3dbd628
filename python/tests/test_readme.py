"""The Python snippets of the README and of the book run.

Every ```python block of README.md runs, in file order, in one namespace
(as a reader pastes them into one session), in a scratch working
directory; so do the blocks of each book page (docs/book/src), one
session per page. A block whose fence is preceded, on the line before, by an HTML
comment starting with `<!-- not run` (for example `<!-- not run: installs
-->`) is skipped; the same marker keeps a ```sh block out of the Rust test
that parses the README's and the book's `auvtrack` commands
(`crates/auvtrack/src/cli.rs`).
"""

from __future__ import annotations

import pathlib

import pytest

NOT_RUN = "<!-- not run"


def python_blocks(readme: str) -> list[tuple[int, str]]:
    """(line number, code) of every ```python block not marked not run."""
    blocks = []
    lines = readme.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].strip() == "```python":
            start = i
            marked = i > 0 and lines[i - 1].lstrip().startswith(NOT_RUN)
            i += 1
            body = []
            while lines[i].strip() != "```":
                body.append(lines[i])
                i += 1
            if not marked:
                blocks.append((start + 1, "\n".join(body) + "\n"))
        i += 1
    return blocks


def test_the_marker_skips_a_block():
    text = "```python\nx = 1\n```\n<!-- not run: needs a cluster -->\n```python\nraise SystemExit\n```\n"
    assert python_blocks(text) == [(1, "x = 1\n")]


def run_blocks(page: pathlib.Path, name: str, tmp_path, monkeypatch) -> int:
    """Run the page's blocks in one namespace; the number of blocks run."""
    blocks = python_blocks(page.read_text(encoding="utf-8"))
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "readme"}
    for line, code in blocks:
        try:
            exec(compile(code, f"{name}:{line}", "exec"), namespace)
        except Exception as e:  # the failing block's line, then the error
            pytest.fail(f"{name} line {line}: the Python block raised {type(e).__name__}: {e}")
    return len(blocks)


def test_every_readme_python_block_runs(root: pathlib.Path, tmp_path, monkeypatch):
    ran = run_blocks(root / "README.md", "README.md", tmp_path, monkeypatch)
    assert ran >= 1, "the README's Python example was not found"


def book_pages() -> list[pathlib.Path]:
    here = pathlib.Path(__file__).resolve().parents[2] / "docs" / "book" / "src"
    # The generated reference pages hold signatures, not examples.
    return sorted(
        p
        for p in here.rglob("*.md")
        if "reference" not in p.parts and python_blocks(p.read_text(encoding="utf-8"))
    )


@pytest.mark.parametrize("page", book_pages(), ids=lambda p: p.name)
def test_every_book_python_block_runs(page: pathlib.Path, root: pathlib.Path, tmp_path, monkeypatch):
    name = str(page.relative_to(root))
    run_blocks(page, name, tmp_path, monkeypatch)


def test_the_book_has_python_blocks():
    names = {p.name for p in book_pages()}
    assert "python.md" in names, names
