"""The atoms a formula mentions."""

from __future__ import annotations

from ldlf import formula as F
from ldlf.traversal import subnodes

__all__ = ["atoms"]


def atoms(f: F.Node) -> frozenset[str]:
    """The names of the atoms in ``f`` (formula, letter or regex).

    Example:
        >>> from ldlf import parse
        >>> sorted(atoms(parse("G(req -> F grant)")))
        ['grant', 'req']
    """
    return frozenset(n.args[0] for n in subnodes(f) if isinstance(n, (F.Atom, F.PAtom)))
