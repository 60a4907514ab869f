"""No import cycle among crashlpm's modules but the declared one: a Fit's methods
``predict`` and ``report`` hand the fit to the layers above from inside the method
(pyproject.toml's import-linter contract states the same two imports)."""

from __future__ import annotations

import grimp

#: the declared imports a cycle may run through (importer, imported)
DECLARED = {("crashlpm.calibrate.result", "crashlpm.predict"),
            ("crashlpm.calibrate.result", "crashlpm.report.fit_report")}


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected parts of more than one module (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(sorted(edges[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(edges[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                part = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    part.append(w)
                    if w == v:
                        break
                if len(part) > 1:
                    out.append(sorted(part))
    return out


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycle_but_the_fit_methods():
    graph = grimp.build_graph("crashlpm")
    edges = {m: {w for w in graph.find_modules_directly_imported_by(m)
                 if (m, w) not in DECLARED} for m in graph.modules}
    assert _cycles(edges) == []
