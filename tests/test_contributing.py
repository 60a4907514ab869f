"""What a contributor relies on: a section that the docs or the code cite by name exists."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: ``docs/page.md, "Section"`` (or ``docs/page.md`, "Section"``, ``docs/page.md),
#: "Section"``) wherever it stands, a comment's line breaks and ``#:`` folded away
_CITATION = re.compile(r'(docs/[\w./-]+\.md)`?\)?,?\s"([A-Z][^"()]*)"')


def _citing_files() -> list[Path]:
    return sorted([*REPO.glob("docs/*.md"), *REPO.glob("docs/studies/*.md"),
                   REPO / "README.md", REPO / "CONTRIBUTING.md",
                   *REPO.glob("src/crashlpm/**/*.py")])


def _titles(page: Path) -> list[str]:
    """The page's headings and the run-in titles of its paragraphs (``*Name.*``)."""
    lines = page.read_text(encoding="utf-8").splitlines()
    return ([re.sub(r"^#+\s*", "", line) for line in lines if line.startswith("#")]
            + [line.lstrip("*") for line in lines if line.startswith("*")])


def test_every_section_cited_by_name_exists():
    cited, missing = 0, []
    for path in _citing_files():
        text = re.sub(r"\s*\n\s*(#:?\s*)?", " ", path.read_text(encoding="utf-8"))
        for doc, section in _CITATION.findall(text):
            page = REPO / doc
            cited += 1
            if not page.is_file():
                missing.append(f"{path.relative_to(REPO)}: {doc} (no such page)")
            elif not any(t.startswith(section) for t in _titles(page)):
                missing.append(f"{path.relative_to(REPO)}: {doc}, \"{section}\"")
    assert cited >= 20        # the pattern still finds the citations
    assert missing == []
