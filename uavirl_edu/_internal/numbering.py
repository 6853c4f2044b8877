"""The paper's own numbers: its equations, sections, figures, tables and algorithms, each with
the phrases that name it, as LaTeX numbers them in the paper's source (``NUMBERING.md``).

:func:`citations` finds every "eq. (N)", "Fig. N", "section N.M", "Table N" and "Algorithm N"
in a text; :func:`check_citations` says which of them the paper does not have, or which sit
next to a phrase that names a different item than the one cited.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

__all__ = ["EQUATIONS", "SECTIONS", "FIGURES", "TABLES", "ALGORITHMS", "Citation",
           "citations", "check_citations"]

EQUATIONS: Mapping[str, tuple[str, ...]] = {
    "1": ("LoS path loss",), "2": ("NLoS path loss",), "3": ("LoS probability",),
    "4": ("average path loss", "probabilistic path loss", "mean path loss"),
    "5": ("SNR",), "6": ("throughput", "uplink rate"),
    "7": ("interference on", "interference of", "interference caused", "interference it causes"),
    "8": ("SINR",), "9": ("UE's rate", "UE rate", "rate loss"),
    **{f"10{letter}": ("optimisation problem", "optimization problem")
       for letter in "abcdefghi"},
    "11": ("feature vector",), "12": ("reward R(s)", "linear reward"),
    "13": (), "14": ("value as",),
    "15": ("feature expectation", "mu_E"), "16": ("epsilon_IRL bound",),
    "17": ("SVM problem",), "18": (), "19a": ("max-margin QP",), "19b": (), "19c": (),
    "20a": ("standard QP form", "standard form"), "20b": (), "20c": (),
    "21": ("matrix G",), "22": ("vector h",), "23": ("tabular Q-learning update",),
    "24": ("greedy policy",), "25": ("linear Q",), "26": ("TD target",),
    "27": ("SGD loss",), "28": ("SGD update", "weight update"), "29": ("MSE loss",),
    "30": ("expert trajectories",), "31": ("BC model",),
}
"""Equation number -> phrases that name it. (10), (19) and (20) stand for their lettered lines."""

SECTIONS: Mapping[str, tuple[str, ...]] = {
    "1": ("introduction",), "1.1": ("related works",), "1.2": ("table of notations",),
    "2": ("system model",), "2.1": ("wireless communication model",),
    "2.2": ("objective definition",),
    "3": (), "3.1": ("apprenticeship learning via IRL",), "3.2": ("SVM problem formulation",),
    "3.3": ("linear function approximation",), "3.4": ("deep Q-network",),
    "3.5": ("behavioural cloning", "behavioral cloning", "BC"),
    "4": ("numerical results",), "4.1": ("simulation environment",),
    "4.2": ("convergence of the IRL",), "4.3": ("convergence of Q-learning",),
    "4.4": ("training phase",), "4.5": ("AL-IRL performance",),
    "4.6": ("unseen by the expert", "unseen states"), "5": ("conclusions",),
}
FIGURES: Mapping[str, tuple[str, ...]] = {
    "1": ("system model",), "2": ("RL vs IRL",), "3": ("DQN approach",),
    "4": ("network",), "5": ("GUI",), "6": ("hyper distance",),
    "7": ("Q-learning accumulated reward",), "8": ("DQN accumulated reward",),
    "9": ("training phase",), "10": (), "11": (),
    "12": (), "13": (),
}
TABLES: Mapping[str, tuple[str, ...]] = {"1": ("notation",), "2": ("simulation parameters",)}
ALGORITHMS: Mapping[str, tuple[str, ...]] = {
    "1": ("AL-IRL",), "2": ("Q-learning with LFA", "linear function approximation"),
    "3": (),
}
_TABLES = {"equation": EQUATIONS, "section": SECTIONS, "figure": FIGURES, "table": TABLES,
           "algorithm": ALGORITHMS}

_NUMBER = r"\(?\d+[a-i]?\)?"
_LIST = rf"{_NUMBER}(?:\s*(?:-|–|to)\s*{_NUMBER}|\s*(?:,|and|or)\s*\(\d+[a-i]?\))*"
_PATTERNS = {
    "equation": re.compile(rf"\b(?:[Ee]qs?\.|[Ee]quations?|[Pp]roblem|[Oo]bjective|"
                           rf"[Cc]onstraints?)\s*({_LIST})"),
    "section": re.compile(r"\b[Ss]ections?\s+(\d(?:\.\d)?(?:\s*(?:-|–|,|and|or|to)\s*\d(?:\.\d)?)*)"
                          r"(?![\d.]*\d)"),
    "figure": re.compile(r"\b(?:Figs?\.|Figures?)\s*(\d+(?:\s*(?:-|–|,|and|or|to)\s*\d+)*)"),
    "table": re.compile(r"\bTables?\s+(\d+)\b"),
    "algorithm": re.compile(r"\bAlgorithms?\s+(\d+(?:\s*(?:-|–|,|and|or|to)\s*\d+)*)\b"),
}


@dataclass(frozen=True)
class Citation:
    """One number cited in a text: its kind, the number as written, where it starts."""

    kind: str
    number: str
    start: int
    end: int


def _expand(kind: str, text: str) -> list[str]:
    """'(1)-(4)' -> 1, 2, 3, 4; '(10a)-(10i)' -> 10a .. 10i; '3.3-3.5' -> 3.3, 3.4, 3.5."""
    tokens = re.findall(r"\d+(?:\.\d)?[a-i]?|-|–|to", text)
    numbers: list[str] = []
    pending_range = False
    for token in tokens:
        if token in ("-", "–", "to"):
            pending_range = bool(numbers)
            continue
        if pending_range:
            numbers.extend(_between(numbers[-1], token))
        numbers.append(token)
        pending_range = False
    return numbers


def _between(first: str, last: str) -> list[str]:
    """The numbers strictly between ``first`` and ``last`` of a range."""
    a, b = re.fullmatch(r"(\d+)(?:\.(\d))?([a-i]?)", first), re.fullmatch(
        r"(\d+)(?:\.(\d))?([a-i]?)", last)
    if a is None or b is None:
        return []
    if a[3] and b[3] and a[1] == b[1]:
        return [f"{a[1]}{chr(c)}" for c in range(ord(a[3]) + 1, ord(b[3]))]
    if a[2] is not None and b[2] is not None and a[1] == b[1]:
        return [f"{a[1]}.{k}" for k in range(int(a[2]) + 1, int(b[2]))]
    if a[2] is None and b[2] is None and not a[3] and not b[3]:
        return [str(k) for k in range(int(a[1]) + 1, int(b[1]))]
    return []


def citations(text: str) -> Iterator[Citation]:
    """Every number the text cites from the paper."""
    for kind, pattern in _PATTERNS.items():
        for match in pattern.finditer(text):
            for number in _expand(kind, match.group(1)):
                yield Citation(kind, number, match.start(), match.end())


def _known(kind: str, number: str) -> bool:
    table = _TABLES[kind]
    return number in table or (kind == "equation" and f"{number}a" in table)


def check_citations(text: str, window: int = 12) -> list[str]:
    """Problems with the citations of ``text``, one line each: a number the paper does not
    have, or a citation right after a phrase (ending at most ``window`` characters before
    it, as in "the TD target (eq. (26))") that names a different item of the same kind."""
    problems = []
    groups: dict[tuple[int, int, str], list[Citation]] = {}
    for cite in citations(text):
        groups.setdefault((cite.start, cite.end, cite.kind), []).append(cite)
    previous_end = 0
    for (start, end, kind), cites in sorted(groups.items()):
        written = text[start:end]
        line = text.count("\n", 0, start) + 1
        keyword = re.match(r"[A-Za-z]+", written)
        word = keyword.group().lower() if keyword else ""
        crowded = previous_end > max(0, start - 4 * window)  # a phrase here may name that one
        before = text[max(0, start - 4 * window, previous_end):start]
        previous_end = max(previous_end, end)
        unknown = [c.number for c in cites if not _known(kind, c.number)]
        if unknown:
            problems.append(f"line {line}: {written!r}: the paper has no {kind} "
                            f"{', '.join(unknown)}")
            continue
        if word == "objective" and any(not c.number.startswith("10") for c in cites):
            problems.append(f"line {line}: {written!r}: the paper's objective is (10a)-(10i)")
            continue
        if crowded or word in ("problem", "objective", "constraint", "constraints"):
            continue
        nearest: tuple[int, int, str] | None = None
        for names in _TABLES[kind].values():
            for name in names:
                for found in re.finditer(rf"(?<![\w-]){re.escape(name)}(?![\w-])", before,
                                         flags=re.IGNORECASE):
                    key = (found.end(), len(name), name)
                    if key[0] < len(before) - window:
                        continue
                    if nearest is None or key[:2] > nearest[:2]:
                        nearest = key
        if nearest is None:
            continue
        cited = {c.number for c in cites} | {c.number.rstrip("abcdefghi") for c in cites}
        owners = {n for n, names in _TABLES[kind].items() if nearest[2] in names}
        if not (owners | {n.rstrip("abcdefghi") for n in owners}) & cited:
            problems.append(f"line {line}: {written!r} follows {nearest[2]!r}, which names "
                            f"the paper's {kind} {', '.join(sorted(owners))}")
    return problems
