"""The MTBDD manager: reduction, hash-consing, apply/map against truth tables, export/load."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ldlf.automata.bdd import MTBDD

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, database=None)


def build(mgr: MTBDD, table: list[int], var: int = 0, offset: int = 0) -> int:
    """The diagram of ``mask -> table[mask]`` over variables var..nvars-1 (bit i = var i)."""
    if var == mgr.nvars:
        return mgr.leaf(table[offset])
    lo = build(mgr, table, var + 1, offset)
    hi = build(mgr, table, var + 1, offset + (1 << var))
    return mgr.node(var, lo, hi)


def tables(nvars: int) -> st.SearchStrategy[list[int]]:
    return st.lists(st.integers(0, 2), min_size=1 << nvars, max_size=1 << nvars)


def test_reduction_and_hash_consing() -> None:
    m = MTBDD(2)
    f, t = m.leaf(False), m.leaf(True)
    assert m.leaf(False) == f and f != t
    assert m.node(0, f, f) == f  # equal children: no node
    a = m.node(0, f, t)
    assert m.node(0, f, t) == a
    size = len(m)
    m.node(0, f, t)
    assert len(m) == size
    assert m.is_leaf(f) and not m.is_leaf(a)


@SETTINGS
@given(tables(3))
def test_build_evaluate_and_canonicity(table: list[int]) -> None:
    m = MTBDD(3)
    root = build(m, table)
    assert [m.evaluate(root, mask) for mask in range(8)] == table
    assert build(m, table) == root  # the same function is the same node
    # canonical: the number of distinct leaves reached is the number of distinct values
    assert sorted(m.value[n] for n in m.leaves(root)) == sorted(set(table))


@SETTINGS
@given(tables(3), tables(3))
def test_apply_is_pointwise(x: list[int], y: list[int]) -> None:
    m = MTBDD(3)
    a, b = build(m, x), build(m, y)
    memo: dict[tuple[int, int], int] = {}
    r = m.apply(lambda u, v: u * 3 + v, a, b, memo)
    assert [m.evaluate(r, k) for k in range(8)] == [u * 3 + v for u, v in zip(x, y, strict=True)]
    # equal functions, equal nodes: apply agrees with building the table directly
    assert r == build(m, [u * 3 + v for u, v in zip(x, y, strict=True)])


@SETTINGS
@given(tables(3))
def test_map_leaves(table: list[int]) -> None:
    m = MTBDD(3)
    r = m.map_leaves(lambda v: v % 2, build(m, table), {})
    assert r == build(m, [v % 2 for v in table])


@SETTINGS
@given(tables(3))
def test_leaves_in_low_first_order(table: list[int]) -> None:
    m = MTBDD(3)
    root = build(m, table)
    # first appearance along letters ordered with variable 0 most significant, low first
    order: list[int] = []
    for bits in range(8):
        mask = sum(((bits >> (2 - i)) & 1) << i for i in range(3))
        v = table[mask]
        if v not in order:
            order.append(v)
    assert [m.value[n] for n in m.leaves(root)] == order


@SETTINGS
@given(tables(3))
def test_paths_partition_the_letters(table: list[int]) -> None:
    m = MTBDD(3)
    root = build(m, table)
    covered = [0] * 8
    for cube, value in m.paths(root):
        for mask in range(8):
            if all(((mask >> v) & 1) == int(b) for v, b in cube.items()):
                covered[mask] += 1
                assert table[mask] == value
    assert covered == [1] * 8


@SETTINGS
@given(tables(2))
def test_export_and_load_with_a_variable_map(table: list[int]) -> None:
    m = MTBDD(2)
    root = build(m, table)
    nodes: list[tuple[int, int, int]] = []
    flat = m.export(root, lambda v: v, nodes, {})
    for i, (_v, lo, hi) in enumerate(nodes):
        assert lo < i and hi < i  # children before parents
    # load into a manager with 4 variables, the old ones becoming 1 and 3
    big = MTBDD(4)
    (loaded,) = big.load(tuple(nodes), (flat,), (1, 3), lambda code: code)
    for mask in range(16):
        small = ((mask >> 1) & 1) | (((mask >> 3) & 1) << 1)
        assert big.evaluate(loaded, mask) == table[small]


def test_new_leaves_skips_visited_nodes() -> None:
    m = MTBDD(2)
    a = build(m, [0, 1, 0, 1])  # depends on variable 0 only
    b = build(m, [0, 1, 2, 2])
    visited: set[int] = set()
    first = [m.value[n] for n in m.new_leaves(a, visited)]
    assert first == [0, 1]
    assert [m.value[n] for n in m.new_leaves(b, visited)] == [2]  # 0 and 1 already seen
    assert m.new_leaves(a, visited) == []


def test_thirty_variable_disjunction_is_linear() -> None:
    m = MTBDD(30)
    f, t = m.leaf(False), m.leaf(True)
    memo: dict[tuple[int, int], int] = {}
    acc = f
    for v in range(30):
        acc = m.apply(lambda x, y: x or y, acc, m.node(v, f, t), memo)
    rows: list[tuple[int, int, int]] = []
    m.export(acc, int, rows, {})
    assert len(rows) == 30  # one node per variable, never 2^30 letters
    assert m.evaluate(acc, 1 << 29) is True and m.evaluate(acc, 0) is False
