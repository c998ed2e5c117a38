"""Exports of a DFA: DOT and JSON text (pure functions), and images through Graphviz."""

from __future__ import annotations

import json
import shutil
import subprocess

from ldlf.automata.dfa import DFA
from ldlf.errors import AutomatonError

__all__ = ["to_dot", "to_json", "render"]


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(dfa: DFA, *, hide_sink: bool = False, name: str = "dfa") -> str:
    """Graphviz DOT text of ``dfa``.

    An arrow into the initial state, accepting states as double circles, edges labelled
    with guards in formula syntax; the rejecting sink optionally hidden.

    Example:
        >>> from ldlf import automata
        >>> "doublecircle" in automata.compile("F a").to_dot()
        True
    """
    hidden = dfa.sinks if hide_sink else frozenset()
    lines = [
        f"digraph {_quote(name)} {{",
        "  rankdir=LR;",
        '  node [shape=circle, fontname="Helvetica"];',
        '  edge [fontname="Helvetica"];',
        '  __start [shape=point, label=""];',
        f"  __start -> {dfa.initial};",
    ]
    for q in dfa.states:
        if q in hidden:
            continue
        shape = "doublecircle" if q in dfa.accepting else "circle"
        lines.append(f"  {q} [shape={shape}];")
    for q in dfa.states:
        if q in hidden:
            continue
        for guard, t in dfa.transitions(q):
            if t in hidden:
                continue
            lines.append(f"  {q} -> {t} [label={_quote(guard)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_json(dfa: DFA) -> str:
    """JSON text of ``dfa``.

    The keys: ``atoms``, ``initial``, ``accepting``, ``num_states`` and ``transitions``
    (a list of ``{"source", "guard", "target"}``).

    Example:
        >>> import json
        >>> from ldlf import automata
        >>> json.loads(automata.compile("a").to_json())["atoms"]
        ['a']
    """
    data = {
        "atoms": list(dfa.atoms),
        "initial": dfa.initial,
        "accepting": sorted(dfa.accepting),
        "num_states": dfa.num_states,
        "transitions": [
            {"source": q, "guard": g, "target": t}
            for q in dfa.states
            for g, t in dfa.transitions(q)
        ],
    }
    return json.dumps(data, indent=2) + "\n"


def graphviz_dot(fmt: str = "svg") -> str:
    """The path of Graphviz's ``dot``, needed to write ``fmt`` (SVG, PNG).

    Raises:
        AutomatonError: Graphviz is not installed.
    """
    exe = shutil.which("dot")
    if exe is None:
        raise AutomatonError(
            f"expected Graphviz 'dot' on PATH to write {fmt.upper()} "
            "(apt-get install graphviz), actually: not found"
        )
    return exe


def render(dot_text: str, fmt: str = "svg") -> bytes:
    """Run Graphviz ``dot`` on DOT text.

    Raises:
        AutomatonError: Graphviz is not installed, or it failed.
    """
    exe = graphviz_dot(fmt)
    proc = subprocess.run(
        [exe, f"-T{fmt}"], input=dot_text.encode(), capture_output=True, check=False
    )
    if proc.returncode != 0:
        raise AutomatonError(f"Graphviz failed: {proc.stderr.decode(errors='replace')}")
    return proc.stdout
