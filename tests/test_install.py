"""What is installed takes no generic top-level name: ``automata-lib`` works beside ldlf.

``automata-lib`` installs a top-level ``automata`` package; ldlf's automata are
``ldlf.automata``.  The imports run in a fresh interpreter outside the checkout (whose
``automata/`` folder would otherwise shadow both).  Skipped where ``automata-lib`` is not
installed (it is in the ``test`` extra).
"""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import sys
from pathlib import Path

import pytest

CODE = """
import automata
from automata.fa.dfa import DFA as LibDFA
from ldlf import automata as ours

lib = LibDFA(
    states={"q0", "q1"}, input_symbols={"a"}, initial_state="q0", final_states={"q1"},
    transitions={"q0": {"a": "q1"}, "q1": {"a": "q1"}},
)
dfa = ours.compile("F a")
assert lib.accepts_input("aa") and not lib.accepts_input("")
assert dfa.accepts([{"a"}]) and not dfa.accepts([])
assert automata.__name__ == "automata" and ours.__name__ == "ldlf.automata"
print(automata.__file__)
print(ours.__file__)
"""


def test_automata_lib_and_ldlf_automata_import_side_by_side(tmp_path: Path) -> None:
    try:
        lib = importlib.metadata.distribution("automata-lib")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("automata-lib is not installed (pip install automata-lib)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run(
        [sys.executable, "-c", CODE],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    theirs, ours = (Path(line) for line in done.stdout.split())
    assert theirs == Path(lib.locate_file("automata/__init__.py")).resolve()
    assert ours.parent.name == "automata" and ours.parent.parent.name == "ldlf"
