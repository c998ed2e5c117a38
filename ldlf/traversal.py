"""Iterative post-order folds over the node DAG: no transformation ever recurses in Python.

Every transformation (printing, NNF, translation, atoms, evaluation) is written as a fold:
a function that gets a node and the already computed results of its children.  The fold
visits each distinct node once (the DAG is shared), with an explicit stack, so a formula of
10,000 nested operators is no deeper for Python than a formula of one.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from typing import TypeVar

from ldlf.formula import Node

__all__ = ["fold", "fold_keyed", "subnodes"]

R = TypeVar("R")
K = TypeVar("K", bound=Hashable)
H = TypeVar("H", bound=Hashable)


def fold(
    root: Node, combine: Callable[[Node, Sequence[R]], R], cache: dict[Node, R] | None = None
) -> R:
    """Fold ``combine`` bottom-up over the sub-nodes of ``root``.

    Args:
        root: the node to fold.
        combine: called as ``combine(node, results_of_children)`` once per distinct node.
        cache: optional memo shared between calls (keyed on interned nodes).

    Returns:
        ``combine`` applied at ``root``.
    """
    memo: dict[Node, R] = {} if cache is None else cache
    return fold_keyed(root, _ident, _children, combine, memo)


def fold_keyed(
    root: K,
    key: Callable[[K], H],
    children: Callable[[K], Sequence[K]],
    combine: Callable[[K, Sequence[R]], R],
    memo: dict[H, R],
) -> R:
    """General iterative fold over items with explicit ``children`` (e.g. (node, polarity)).

    Args:
        root: the item to fold.
        key: memo key of an item.
        children: the items whose results ``combine`` needs, in order.
        combine: ``combine(item, results)``.
        memo: results already computed, updated in place.
    """
    rk = key(root)
    if rk in memo:
        return memo[rk]
    # An entry is (item, its key, its children once expanded): ``children`` and ``key`` are
    # called once per item visited, which matters when ``children`` builds nodes (∂ does).
    stack: list[tuple[K, H, Sequence[K] | None]] = [(root, rk, None)]
    while stack:
        item, k, kids = stack.pop()
        if kids is not None:
            memo[k] = combine(item, [memo[key(c)] for c in kids])
            continue
        if k in memo:
            continue
        kids = children(item)
        pending = [(c, ck, None) for c in reversed(kids) if (ck := key(c)) not in memo]
        if not pending:
            memo[k] = combine(item, [memo[key(c)] for c in kids])
            continue
        stack.append((item, k, kids))
        stack.extend(pending)
    return memo[rk]


def _ident(n: Node) -> Node:
    return n


def _children(n: Node) -> tuple[Node, ...]:
    return n.children


def subnodes(root: Node) -> list[Node]:
    """All distinct sub-nodes of ``root`` (root included), children before parents."""
    order: list[Node] = []

    def collect(n: Node, _: Sequence[None]) -> None:
        order.append(n)

    fold(root, collect)
    return order
