#!/usr/bin/env python3
"""Check the links of README.md and of the book (docs/book/src).

Every relative link must name an existing file, and every #anchor a
heading of its target page, with anchors made as mdBook (and GitHub) make
them from headings: lowercase, letters, digits, `-` and `_` kept, spaces
turned into `-`, everything else dropped; a repeated heading gets `-1`,
`-2`, …. A book page may link outside the book only to crates, packages,
standards, DOIs and source repositories (ALLOWED_HOSTS), and must not link
to files outside docs/book/src (they are not in the built book).
{{#include …}} lines are followed so that the headings of an included file
count as the including page's.

    python3 scripts/check-links.py      # exit 1 and one line per bad link
"""

from __future__ import annotations

import pathlib
import re
import sys
import urllib.parse

ROOT = pathlib.Path(__file__).resolve().parent.parent
BOOK = ROOT / "docs" / "book" / "src"
ALLOWED_HOSTS = (
    "crates.io",
    "docs.rs",
    "pypi.org",
    "doi.org",
    "github.com",
    "gitlab.com",
    "www.iso.org",
    "peps.python.org",
    "fmi-standard.org",
)

FENCE = re.compile(r"^\s*(```|~~~)")
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
INCLUDE = re.compile(r"(?<!\\)\{\{#include\s+([^}\s]+)\s*\}\}")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def expand(path: pathlib.Path, depth: int = 0) -> str:
    """The page's text with {{#include}} lines replaced by the files."""
    text = path.read_text(encoding="utf-8")
    if depth > 5:
        return text

    def include(m: re.Match) -> str:
        target = (path.parent / m.group(1).split(":")[0]).resolve()
        return expand(target, depth + 1) if target.exists() else m.group(0)

    return INCLUDE.sub(include, text)


def prose_lines(text: str):
    """(line number, line) outside fenced code blocks."""
    fenced = False
    for n, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield n, line


def slug(heading: str) -> str:
    text = re.sub(r"`([^`]*)`", r"\1", heading)  # inline code: its text
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", text)  # links: their text
    text = re.sub(r"<[^>]+>", "", text)  # HTML tags
    text = text.replace("*", "").replace("\\", "")
    out = []
    for ch in text.strip():
        if ch.isalnum() or ch in "-_":
            out.append(ch.lower())
        elif ch.isspace():
            out.append("-")
    return "".join(out)


def anchors(path: pathlib.Path) -> set[str]:
    seen: dict[str, int] = {}
    found = set()
    for _, line in prose_lines(expand(path)):
        m = HEADING.match(line)
        if not m:
            continue
        base = slug(m.group(2))
        n = seen.get(base, 0)
        seen[base] = n + 1
        found.add(base if n == 0 else f"{base}-{n}")
        for explicit in re.findall(r"\{#([^}\s]+)\}", line):
            found.add(explicit)
    return found


def check(page: pathlib.Path, in_book: bool) -> list[str]:
    problems = []
    text = expand(page)
    rel = page.relative_to(ROOT)
    for n, line in prose_lines(text):
        for m in LINK.finditer(re.sub(r"`[^`]*`", "``", line)):
            target = m.group(1)
            where = f"{rel}:{n}: {target}"
            parsed = urllib.parse.urlparse(target)
            if parsed.scheme in ("http", "https"):
                if in_book and not parsed.netloc.endswith(ALLOWED_HOSTS):
                    problems.append(f"{where}: links outside the book (allowed: {', '.join(ALLOWED_HOSTS)})")
                continue
            if parsed.scheme in ("mailto",):
                continue
            if parsed.scheme:
                problems.append(f"{where}: unexpected scheme")
                continue
            file_part, _, anchor = target.partition("#")
            dest = (page.parent / urllib.parse.unquote(file_part)).resolve() if file_part else page
            if not dest.exists():
                problems.append(f"{where}: no such file")
                continue
            if in_book and not dest.is_relative_to(BOOK.resolve()):
                problems.append(f"{where}: outside docs/book/src, not part of the built book")
                continue
            if anchor:
                if dest.suffix != ".md":
                    problems.append(f"{where}: an anchor into a file that is not Markdown")
                elif anchor not in anchors(dest):
                    problems.append(f"{where}: no heading with anchor #{anchor} in {dest.relative_to(ROOT)}")
    return problems


def main() -> int:
    problems = check(ROOT / "README.md", in_book=False)
    pages = sorted(BOOK.rglob("*.md"))
    for page in pages:
        problems += check(page, in_book=True)
    summary = BOOK / "SUMMARY.md"
    listed = {(BOOK / m).resolve() for m in re.findall(r"\]\(([^)]+\.md)\)", summary.read_text(encoding="utf-8"))}
    for page in pages:
        if page != summary and page.resolve() not in listed:
            problems.append(f"{page.relative_to(ROOT)}: not in SUMMARY.md (mdBook would not build it)")
    for p in problems:
        print(p)
    print(f"checked README.md and {len(pages)} book pages: {len(problems)} problem(s)", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
