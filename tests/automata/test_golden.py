"""Golden lists (``examples/golden/*.txt``): formulas with the size of their minimal DFA.

Every entry is compiled and its state count compared with the file.  The counts in the
files are the families' known minimal sizes, not our compiler's output; for the small
entries this test confirms them independently: it builds the residual automaton of the
formula from the reference semantics alone (states = classes of traces by their future
behaviour, see ``oracle_automata.residual_dfa``), checks that it has the expected number
of states and that it accepts the same language as the compiled DFA.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import pytest
from oracle_automata import ResidualDFA, letters, mismatches, residual_dfa

from ldlf import automata, load_spec, parse
from ldlf.atoms import atoms as atoms_of
from ldlf.automata import DFA
from ldlf.formula import Formula

GOLDEN = Path(__file__).resolve().parents[2] / "examples" / "golden"


def read_golden(path: Path) -> list[tuple[int, str, int]]:
    """``(line number, formula, expected states)`` of a golden list."""
    out = []
    for lineno, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        text, _, count = line.rpartition("#")
        out.append((lineno, text.strip(), int(count)))
    return out


ENTRIES = [
    (f"{p.stem}:{lineno}", text, n)
    for p in sorted(GOLDEN.glob("*.txt"))
    for lineno, text, n in read_golden(p)
]


def test_golden_lists_exist() -> None:
    families = {e[0].split(":")[0] for e in ENTRIES}
    assert {
        "e_pattern",
        "f_chain",
        "ldlf_seq",
        "u_right",
        "u_left",
        "nth_last",
        "x_chain",
        "s_pattern",
        "gf_and",
        "misc",
    } <= families
    assert len(ENTRIES) >= 150


@pytest.mark.parametrize(("where", "text", "expected"), ENTRIES, ids=[e[0] for e in ENTRIES])
def test_compiled_size(where: str, text: str, expected: int) -> None:
    assert automata.compile(text).num_states == expected, where


def same_language(a: DFA, b: ResidualDFA) -> bool:
    alphabet = letters(b.atoms)
    start = (a.initial, b.initial)
    seen = {start}
    queue = deque([start])
    while queue:
        p, q = queue.popleft()
        if (p in a.accepting) != (q in b.accepting):
            return False
        for x in alphabet:
            nxt = (a.step(p, x), b.step(q, x))
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return True


def _brute_cases() -> list[tuple[str, str, int, int]]:
    """The entries cheap enough for brute force, with a check length for each."""
    cases = []
    for where, text, n in ENTRIES:
        k = len(atoms_of(parse(text)))
        if k <= 1 and n <= 10:  # a run of n-1 letters may be needed to see every state
            cases.append((where, text, n, n + 1))
        elif k == 2 and n <= 9:
            cases.append((where, text, n, 4))
        elif k == 3 and n <= 8:
            cases.append((where, text, n, 3))
    return cases


BRUTE = _brute_cases()


@pytest.mark.parametrize(
    ("where", "text", "expected", "check_len"), BRUTE, ids=[c[0] for c in BRUTE]
)
def test_expected_size_from_the_semantics(
    where: str, text: str, expected: int, check_len: int
) -> None:
    f = parse(text)
    residual = residual_dfa(f, sorted(atoms_of(f)), check_len, samples=200, sample_len=10)
    assert residual.num_states == expected, (
        f"{where}: the semantics has "
        f"{residual.num_states} residuals, the golden list says {expected}"
    )
    assert same_language(automata.compile(f), residual), where


def test_brute_force_covers_every_family() -> None:
    assert {c[0].split(":")[0] for c in BRUTE} >= {
        "e_pattern",
        "s_pattern",
        "gf_and",
        "c1_pattern",
        "c2_pattern",
        "f_chain",
        "ldlf_seq",
        "x_chain",
        "nth_last",
        "ldlf_nth_last",
        "u_right",
        "u_left",
        "misc",
    }


# --- the example spec files ------------------------------------------------------------------
SPECS = [
    (f"{p.name}:{s.name}", s.formula)
    for p in sorted((GOLDEN.parent).glob("*.ltlf"))
    for s in load_spec(p)
]


@pytest.mark.parametrize(("where", "f"), SPECS, ids=[s[0] for s in SPECS])
def test_example_spec_entries(where: str, f: Formula) -> None:
    """Every goal of ``examples/*.ltlf``: right on every short trace, and minimal."""
    atoms = tuple(sorted(atoms_of(f)))
    dfa = automata.compile(f)
    bad = mismatches(dfa, f, atoms, 4 if len(atoms) <= 2 else 3)
    assert not bad, f"{where}: (trace, automaton, semantics) {bad}"
    residual = residual_dfa(f, atoms, 3, samples=200, sample_len=8)
    assert residual.num_states == dfa.num_states, where
    assert same_language(dfa, residual), where


def test_example_specs_exist() -> None:
    assert len(SPECS) >= 10
