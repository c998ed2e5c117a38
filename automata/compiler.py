"""``automata.compile``: LTLf/LDLf formula → minimal, complete, canonically numbered DFA."""

from __future__ import annotations

from automata.construct import explore
from automata.dfa import DFA
from automata.minimize import minimize
from ldlf.formula import Formula
from ldlf.reader import parse

__all__ = ["compile"]


def compile(formula: Formula | str, *, max_states: int | None = None) -> DFA:  # noqa: A001
    """Compile a formula (or formula text) to its minimal DFA.

    Args:
        formula: an ldlf formula, or text in the formula syntax.
        max_states: give up with :class:`ldlf.AutomatonError` beyond this many states
            during construction (protects against state explosion).

    Raises:
        ParseError: the text does not parse.
        AutomatonError: the state limit was exceeded.

    Example:
        >>> import automata
        >>> dfa = automata.compile("F(a & X b)")
        >>> dfa.num_states, dfa.accepts([{"a"}, {"b"}]), dfa.accepts([{"b"}])
        (3, True, False)
    """
    f = parse(formula) if isinstance(formula, str) else formula
    ex = explore(f, max_states=max_states)
    return minimize(ex.atoms, ex.mgr, ex.roots, ex.accepting)
