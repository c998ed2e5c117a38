"""Cross-tool checks against LTLf2DFA 2.0 and MONA (the ``bench`` extra; skipped without them).

* PPLTL state counts: for random pure-past formulas (seeded), our minimal DFA has as many
  states as LTLf2DFA's ``-l ppltl`` automaton (its DOT, MONA's leading state left out).
* ``DFA.from_mona`` on MONA's listing (what LTLf2DFA reads) gives exactly
  ``automata.compile`` -- same states, same numbering -- for PPLTL and LTLf formulas.
* ``DFA.to_mona`` output is read by MONA itself: a MONA program imports our file and MONA
  decides that it is equivalent to LTLf2DFA's own encoding of the formula (and, as a check
  that the test can fail, not equivalent to its negation); ``dfa2dot`` converts it.
"""

from __future__ import annotations

import random
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path

import pytest

from ldlf import automata
from ldlf import formula as F
from ldlf.automata import DFA
from ldlf.formula import FACTORY as M
from ldlf.traversal import fold, subnodes

ltlf2dfa = pytest.importorskip("ltlf2dfa", reason="LTLf2DFA (the bench extra) not installed")
if shutil.which("mona") is None:  # pragma: no cover - depends on the machine
    pytest.skip("MONA not installed (apt-get install mona)", allow_module_level=True)

from ltlf2dfa.base import MonaProgram  # noqa: E402
from ltlf2dfa.parser.ltlf import LTLfParser  # noqa: E402
from ltlf2dfa.parser.ppltl import PPLTLParser  # noqa: E402

SEED = 20261216
ATOMS = ("a", "b", "c")


def random_past(rng: random.Random, depth: int) -> F.Formula:
    """A random pure-past formula (before the `Y` wrap that makes it past if it is not)."""
    if depth == 0 or rng.random() < 0.2:
        return rng.choice([M.atom(a) for a in ATOMS] * 3 + [M.start(), M.prop_true()])
    op = rng.randrange(9)
    sub = lambda: random_past(rng, depth - 1)  # noqa: E731
    if op == 0:
        return M.not_(sub())
    if op == 1:
        return M.and_(sub(), sub())
    if op == 2:
        return M.or_(sub(), sub())
    if op == 3:
        return M.yesterday(sub())
    if op == 4:
        return M.weak_yesterday(sub())
    if op == 5:
        return M.once(sub())
    if op == 6:
        return M.historically(sub())
    if op == 7:
        return M.since(sub(), sub())
    return M.trigger(sub(), sub())


def peer_text(f: F.Formula) -> str:
    """``f`` fully parenthesised in LTLf2DFA's syntax (its S/P precedence differs from ours)."""

    def show(n: F.Node, k: Sequence[str]) -> str:
        match n:
            case F.Atom():
                return n.name
            case F.PropTrue() | F.TT():
                return "true"
            case F.PropFalse() | F.FF():
                return "false"
            case F.Start():
                return "start"
            case F.Not():
                return f"!({k[0]})"
            case F.And():
                return "(" + " & ".join(k) + ")"
            case F.Or():
                return "(" + " | ".join(k) + ")"
            case F.Implies():
                return f"(({k[0]}) -> ({k[1]}))"
            case F.Equiv():
                return f"(({k[0]}) <-> ({k[1]}))"
        unary = {F.Yesterday: "Y", F.WeakYesterday: "WY", F.Once: "O", F.Historically: "H"}
        if type(n) in unary:
            return f"{unary[type(n)]}({k[0]})"
        binary = {F.Since: "S", F.Trigger: "P"}
        return f"(({k[0]}) {binary[type(n)]} ({k[1]}))"

    return fold(f, show)


def formulas(count: int) -> list[F.Formula]:
    rng = random.Random(SEED)
    out: list[F.Formula] = []
    while len(out) < count:
        f = random_past(rng, rng.randint(1, 4))
        if not any(isinstance(n, F.PAST_TYPES) for n in subnodes(f)):
            f = M.yesterday(f)
        out.append(f)
    return out


def dot_states(dot: str) -> int:
    """The number of states in LTLf2DFA's DOT (the state numbers on edges, 'init' aside)."""
    states: set[str] = set()
    for line in dot.splitlines():
        if "->" in line and "init" not in line:
            left, _, right = line.partition("->")
            states.add(left.strip())
            states.add(right.split("[")[0].strip().rstrip(";"))
    return len(states)


PAST = formulas(60)


@pytest.mark.parametrize("f", PAST, ids=[str(f) for f in PAST])
def test_ppltl_state_counts_and_automata_equal_ltlf2dfa(f: F.Formula) -> None:
    peer = PPLTLParser()(peer_text(f))
    ours = automata.compile(f)
    assert dot_states(peer.to_dfa()) == ours.num_states
    theirs = DFA.from_mona(peer.to_dfa(mona_dfa_out=True), lower=True)
    assert theirs.num_states == ours.num_states
    if theirs.atoms == ours.atoms:
        assert theirs == ours  # same minimal automaton, same canonical numbering
    else:  # MONA left out a variable that the formula does not read
        assert theirs.equivalent(ours)


@pytest.mark.parametrize(
    "text", ["F a", "G(a -> X b)", "a U (b R !c)", "G(req -> F grant)", "WX a & F b"]
)
def test_from_mona_of_ltlf2dfa_ltlf(text: str) -> None:
    out = LTLfParser()(text).to_dfa(mona_dfa_out=True)
    assert DFA.from_mona(out, lower=True) == automata.compile(text)


def _mona_decides(tmp: Path, f: F.Formula, negate: bool) -> str:
    peer = PPLTLParser()(peer_text(f))
    dfa = automata.compile(f)
    (tmp / "ours.dfa").write_text(dfa.to_mona())
    renames = "".join(f", {a} -> {a.upper()}" for a in dfa.atoms)
    names = [v.upper() for v in peer.find_labels()]
    program = f"{MonaProgram.HEADER};\n"
    if names:
        program += f"var2 {', '.join(sorted(set(names)))};\n"
    enc = peer.to_mona()
    program += f'~(import("ours.dfa"{renames}) <=> {"~" if negate else ""}({enc}));\n'
    (tmp / "check.mona").write_text(program)
    out = subprocess.run(
        ["mona", "-q", "check.mona"], cwd=tmp, capture_output=True, text=True, timeout=60
    )
    return out.stdout + out.stderr


@pytest.mark.parametrize("f", PAST[:15], ids=[str(f) for f in PAST[:15]])
def test_mona_imports_our_dfa_and_finds_it_equivalent(f: F.Formula, tmp_path: Path) -> None:
    if not automata.compile(f).atoms:
        pytest.skip("MONA's import needs a free variable")
    assert "Formula is unsatisfiable" in _mona_decides(tmp_path, f, negate=False)
    assert "Formula is valid" in _mona_decides(tmp_path, f, negate=True)


@pytest.mark.skipif(shutil.which("dfa2dot") is None, reason="dfa2dot not installed")
def test_dfa2dot_reads_our_file(tmp_path: Path) -> None:
    (tmp_path / "x.dfa").write_text(automata.compile("office & Y(!office S coffee)").to_mona())
    subprocess.run(["dfa2dot", "x.dfa", "x.dot"], cwd=tmp_path, check=True, timeout=60)
    dot = (tmp_path / "x.dot").read_text()
    # one record field per state with its status (-1 rejecting, 1 accepting): MONA's leading
    # state, then our 4 states of which 2 accept
    record = next(line for line in dot.splitlines() if "shape=record,label" in line)
    assert record.count("{-1|") == 3 and record.count("{1|") == 2
