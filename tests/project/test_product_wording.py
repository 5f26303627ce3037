"""The product speaks for itself: no "issue N" of the tracker and no file outside the repository in
the code, the benchmarks and the docs; the code cites the method by its sections in docs/method.md,
and each section it cites is there."""

from __future__ import annotations

import re

from support.paths import REPO

ISSUE = re.compile(r"\bissues? ?#?\d+", re.IGNORECASE)
OUTSIDE = re.compile(r"\.\./shared/SPEC|\bSPEC ?§|\bthe SPEC\b")
CITED = re.compile(r"docs/method\.md §(\d+)")
SECTION = re.compile(r"^## §(\d+) ", re.MULTILINE)


def product_files():
    for folder in ("mocap_studio", "benchmarks", "docs", "packaging"):
        for path in sorted((REPO / folder).rglob("*")):
            if path.suffix in {".py", ".md", ".sh", ".spec"} and "__pycache__" not in path.parts:
                yield path
    yield REPO / "README.md"


def test_no_tracker_numbers_and_no_file_outside_the_repository():
    found = []
    for path in product_files():
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if ISSUE.search(line) or OUTSIDE.search(line):
                found.append(f"{path.relative_to(REPO)}:{number}: {line.strip()[:100]}")
    assert not found, "\n".join(found)


def test_every_cited_section_of_the_method_exists():
    sections = set(SECTION.findall((REPO / "docs" / "method.md").read_text(encoding="utf-8")))
    assert sections == {str(n) for n in range(1, 14)}
    cited = set()
    for path in product_files():
        cited |= set(CITED.findall(path.read_text(encoding="utf-8")))
    assert cited and cited <= sections, sorted(cited - sections)
