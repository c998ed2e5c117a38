"""Front-end timings: parse, print, to_nnf, to_ldlf on 10,000-operator formulas, and the
reference semantics on a long trace.

Run from the repository root::

    python benchmarks/frontend.py [--repeat 3] [--size 10000] [--trace-length 200]

Each figure is the best of ``--repeat`` runs (in milliseconds); the formulas built by a run
are dropped before the next one, so interning never turns a repeat into a cache hit.
"""

from __future__ import annotations

import argparse
import gc
import random
import time
from collections.abc import Callable
from typing import Any

from ldlf import evaluate, parse, to_ldlf, to_nnf, to_str  # noqa: E402
from ldlf import formula as F  # noqa: E402
from ldlf.traversal import subnodes  # noqa: E402

#: the 20-operator formula evaluated on a long trace
EVAL_FORMULA = (
    "G(a -> F b) & (a U (b R !c)) & <(a + b)*; c>tt & [true*](<a>tt -> <true*; b>tt) & X WX F last"
)


def operators(f: F.Node) -> int:
    """The number of distinct operator nodes (everything but atoms and constants)."""
    return sum(1 for n in subnodes(f) if n.children)


def nodes(f: F.Node) -> int:
    """The number of distinct nodes (the DAG is shared)."""
    return len(subnodes(f))


#: the clock of the measurements: wall time, or this process's CPU time (steadier on a
#: machine shared with other jobs)
CLOCKS: dict[str, Callable[[], float]] = {"wall": time.perf_counter, "cpu": time.process_time}
_clock = CLOCKS["wall"]


def best_ms(run: Callable[[], Any], repeat: int) -> float:
    """The best time of ``run()`` over ``repeat`` runs, in milliseconds."""
    best = float("inf")
    for _ in range(repeat):
        gc.collect()
        start = _clock()
        result = run()
        best = min(best, _clock() - start)
        del result
    return best * 1000.0


def formula_texts(size: int) -> dict[str, str]:
    """The large formulas of the table, each with ``size`` operators."""
    return {
        f"{size} nested X": "X " * size + "a",
        f"{size}-term conjunction": " & ".join(f"p{i}" for i in range(size + 1)),
        f"chain of {size} U": " U ".join(["a"] * size + ["b"]),
    }


def main(argv: list[str] | None = None) -> int:
    """Print the table of timings."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--size", type=int, default=10_000)
    ap.add_argument("--trace-length", type=int, default=200)
    ap.add_argument(
        "--clock",
        choices=sorted(CLOCKS),
        default="wall",
        help="wall time (default) or CPU time of this process",
    )
    args = ap.parse_args(argv)
    global _clock
    _clock = CLOCKS[args.clock]
    print(f"({args.clock} clock, best of {args.repeat})")

    header = (
        f"{'formula':<24} {'nodes':>6} {'parse ms':>9} {'print ms':>9} "
        f"{'to_nnf ms':>10} {'to_ldlf ms':>11}"
    )
    print(header)
    print("-" * len(header))
    for name, text in formula_texts(args.size).items():
        f = parse(text)
        row = [
            best_ms(lambda t=text: parse(t), args.repeat),
            best_ms(lambda f=f: to_str(f), args.repeat),
            best_ms(lambda f=f: to_nnf(f), args.repeat),
            best_ms(lambda f=f: to_ldlf(f), args.repeat),
        ]
        print(
            f"{name:<24} {nodes(f):>6} "
            + " ".join(f"{v:>{w}.1f}" for v, w in zip(row, (9, 9, 10, 11), strict=True))
        )

    rng = random.Random(0)
    trace = [{x for x in "abc" if rng.random() < 0.4} for _ in range(args.trace_length)]
    g = parse(EVAL_FORMULA)
    core = to_ldlf(g)
    print()
    print(
        f"evaluate on a {args.trace_length}-letter trace "
        f"({operators(g)} operator nodes: {EVAL_FORMULA})"
    )
    print(
        f"  LTLf/LDLf as written   {best_ms(lambda: evaluate(g, trace), args.repeat):>9.1f} ms"
        f"   -> {evaluate(g, trace)}"
    )
    print(
        f"  to_ldlf (core, {operators(core)} op.) "
        f"{best_ms(lambda: evaluate(core, trace), args.repeat):>9.1f} ms"
        f"   -> {evaluate(core, trace)}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
