"""The README's Python snippets run.

Every ```python block of README.md runs, in file order, in one namespace
(as a reader pastes them into one session), in a scratch working
directory. A block whose fence is preceded, on the line before, by an HTML
comment starting with `<!-- not run` (for example `<!-- not run: installs
-->`) is skipped; the same marker keeps a ```sh block out of the Rust test
that parses the README's `auvtrack` commands (`crates/auvtrack/src/cli.rs`).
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


def test_every_readme_python_block_runs(root: pathlib.Path, tmp_path, monkeypatch):
    readme = (root / "README.md").read_text(encoding="utf-8")
    blocks = python_blocks(readme)
    assert len(blocks) >= 2, "the README's Python blocks were not found"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "readme"}
    for line, code in blocks:
        try:
            exec(compile(code, f"README.md:{line}", "exec"), namespace)
        except Exception as e:  # the failing block's line, then the error
            pytest.fail(f"README.md line {line}: the Python block raised {type(e).__name__}: {e}")
