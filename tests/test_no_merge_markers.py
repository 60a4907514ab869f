"""No file of the project keeps a merge's conflict markers."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_MARK = re.compile(r"^(<<<<<<< |>>>>>>> |=======$)", re.M)
_SUFFIXES = {".py", ".md", ".toml", ".txt", ".cfg", ".ini", ".yml", ".yaml", ".json", ".html"}


def test_no_conflict_markers_are_left_in_the_sources_and_docs():
    found = []
    for path in ROOT.rglob("*"):
        parts = set(path.relative_to(ROOT).parts)
        if path.suffix not in _SUFFIXES or parts & {".venv", ".git", "build", ".hypothesis"}:
            continue
        if not path.is_file() or any(p.endswith(".egg-info") for p in parts):
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        found += [f"{path.relative_to(ROOT)}:{text[:m.start()].count(chr(10)) + 1}"
                  for m in _MARK.finditer(text)]
    assert not found, found
