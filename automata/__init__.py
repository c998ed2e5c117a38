"""automata: minimal DFAs for LTLf/LDLf formulas, with symbolic transitions.

Example:
    >>> from ldlf import automata
    >>> dfa = automata.compile("G(req -> F grant)")
    >>> dfa.accepts([{"req"}, {"grant"}]), dfa.accepts([{"req"}])
    (True, False)
"""

from ldlf.automata.compiler import compile  # noqa: A004
from ldlf.automata.dfa import DFA
from ldlf.automata.export import render, to_dot, to_json

__all__ = ["compile", "DFA", "to_dot", "to_json", "render"]
