"""The paper's numbers: the table of uavirl_edu._internal.numbering, and a scan of every chapter,
module, README and results.md for citations the paper does not have or that name another item."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

from uavirl_edu._internal.numbering import (ALGORITHMS, EQUATIONS, FIGURES, SECTIONS,
                                            check_citations, citations)

ROOT = Path(__file__).resolve().parents[2]
NUMBERING_MD = ROOT.parent / "shared" / "paper" / "NUMBERING.md"


def _texts() -> list[tuple[str, str]]:
    texts = [(str(path.relative_to(ROOT)), path.read_text(encoding="utf-8"))
             for path in sorted((ROOT / "uavirl_edu").rglob("*.py"))]
    texts += [(name, (ROOT / name).read_text(encoding="utf-8"))
              for name in ("README.md", "notebooks/README.md", "figures/results.md")
              if (ROOT / name).exists()]
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        notebook = nbformat.read(path, as_version=4)
        for index, cell in enumerate(notebook.cells):
            texts.append((f"{path.relative_to(ROOT)} cell {index}", cell.source))
    return texts


def test_the_table_holds_the_papers_counts() -> None:
    assert [n for n in EQUATIONS if n.isdigit()] == [str(k) for k in range(1, 32) if k not in
                                                      (10, 19, 20)]
    assert {n for n in EQUATIONS if not n.isdigit()} == (
        {f"10{c}" for c in "abcdefghi"} | {f"{k}{c}" for k in (19, 20) for c in "abc"})
    assert list(FIGURES) == [str(k) for k in range(1, 14)]
    assert list(ALGORITHMS) == ["1", "2", "3"]
    assert [s for s in SECTIONS if "." in s] == ["1.1", "1.2", "2.1", "2.2", "3.1", "3.2",
                                                  "3.3", "3.4", "3.5", "4.1", "4.2", "4.3",
                                                  "4.4", "4.5", "4.6"]


@pytest.mark.skipif(not NUMBERING_MD.exists(), reason="the paper's NUMBERING.md is not beside "
                    "this clone")
def test_the_table_matches_numbering_md() -> None:
    text = NUMBERING_MD.read_text(encoding="utf-8")
    rows = [line.split("|")[1].strip() for line in text.splitlines()
            if line.startswith("| (")]
    singles = {row.strip("()") for row in rows if "-" not in row}
    assert singles <= set(EQUATIONS)


@pytest.mark.parametrize("text, problem", [
    ("the TD target (eq. 24)", "names the paper's equation 26"),
    ("the objective (13)", "the paper's objective is (10a)-(10i)"),
    ("BC (section 3.4)", "names the paper's section 3.5"),
    ("the network (Fig. 9)", "names the paper's figure 4"),
    ("section 7 of the paper", "the paper has no section 7"),
    ("Algorithm 4", "the paper has no algorithm 4"),
    ("eq. (32)", "the paper has no equation 32"),
])
def test_the_scan_finds_a_wrong_number(text: str, problem: str) -> None:
    problems = check_citations(text)
    assert len(problems) == 1 and problem in problems[0]


@pytest.mark.parametrize("text", [
    "eq. (26), the TD target", "the TD target, eq. (26)", "eqs. (1)-(4)", "(10a)-(10i)",
    "the network (Fig. 4)", "behavioural cloning (section 3.5)", "Figs. 6-13",
    "sections 3.3-3.5", "the objective (10a)", "Algorithm 3 (the DQN)", "Table 2",
])
def test_the_scan_accepts_a_right_number(text: str) -> None:
    assert check_citations(text) == []


def test_ranges_expand() -> None:
    assert [c.number for c in citations("eqs. (1)-(4)")] == ["1", "2", "3", "4"]
    assert [c.number for c in citations("eqs. (19a)-(19c)")] == ["19a", "19b", "19c"]
    assert [c.number for c in citations("sections 4.4-4.6")] == ["4.4", "4.5", "4.6"]


def test_every_citation_in_the_project_is_the_papers() -> None:
    problems = [f"{where}, {problem}" for where, text in _texts()
                for problem in check_citations(text)]
    assert problems == [], "\n".join(problems)
