"""Deep formulas cost memory linear in their size: peak memory at depth 20,000 is about twice
that at 10,000 (a quadratic cost would make it four times).

Peaks are measured with ``tracemalloc`` (Python allocations only, deterministic), as a ratio,
never as an absolute figure.
"""

from __future__ import annotations

import pickle
import tracemalloc
from collections.abc import Callable

import pytest

from ldlf import parse, to_str

#: ratio of the peaks at 2n and n above which the cost is taken as super-linear
LINEAR = 2.6
SHAPES = {
    "X": ("X ", "a", ""),
    "diamond": ("<a>", "tt", ""),
    "U": ("a U ", "b", ""),
    "->": ("a -> ", "b", ""),
    "<->": ("a <-> ", "b", ""),
    "F": ("F ", "a", ""),
    "GF": ("G F ", "a", ""),
    "nested &": ("!(a & ", "b", ")"),
}


def _text(shape: str, n: int) -> str:
    head, leaf, close = SHAPES[shape]
    return head * n + leaf + close * n


def peak(fn: Callable[[], object]) -> int:
    """Peak traced memory (bytes) while ``fn`` runs."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def ratio(fn_of_n: Callable[[int], Callable[[], object]], n: int = 10_000) -> float:
    small, large = fn_of_n(n), fn_of_n(2 * n)
    return peak(large) / peak(small)


@pytest.mark.parametrize("shape", SHAPES)
def test_printing_is_linear(shape: str) -> None:
    formulas = {n: parse(_text(shape, n)) for n in (10_000, 20_000)}
    assert ratio(lambda n: lambda: to_str(formulas[n])) < LINEAR


@pytest.mark.parametrize("shape", ["X", "U", "nested &"])
def test_pickling_is_linear(shape: str) -> None:
    formulas = {n: parse(_text(shape, n)) for n in (10_000, 20_000)}
    assert ratio(lambda n: lambda: pickle.dumps(formulas[n])) < LINEAR


@pytest.mark.parametrize("shape", ["X", "->", "F"])
def test_parsing_is_linear(shape: str) -> None:
    texts = {n: _text(shape, n) for n in (10_000, 20_000)}
    assert ratio(lambda n: lambda: parse(texts[n])) < LINEAR
