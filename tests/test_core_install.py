"""The core (``pip install ldlf``: lark and numpy) compiles without the ``rl`` extra.

A fresh interpreter runs with the ``rl`` extra's packages made unimportable (a meta-path
finder that refuses them, as if they were not installed): ``ldlf`` imports, the command line
checks and compiles a spec, and ``ldlf train`` says it needs the extra, exit 1.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

BLOCK = """
import sys
BLOCKED = {"torch", "gymnasium", "matplotlib", "PIL", "networkx"}
class Refuse:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None
sys.meta_path.insert(0, Refuse())
from ldlf.cli import main
"""


def _run(code: str, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", BLOCK + code],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_the_core_compiles_a_spec_without_the_rl_extra(tmp_path: Path) -> None:
    out = tmp_path / "dfas"
    code = (
        f"rc = main(['compile', 'examples/sapientino.ltlf', '-o', {str(out)!r}])\n"
        "assert rc == 0, rc\n"
        "assert main(['check', '-e', 'G(req -> F grant)']) == 0\n"
        "assert not [m for m in BLOCKED if m in sys.modules]\n"
    )
    done = _run(code, tmp_path)
    assert done.returncode == 0, done.stderr
    assert sorted(p.suffix for p in out.iterdir()) and all(
        p.suffix == ".dot" for p in out.iterdir()
    )


def test_train_without_the_rl_extra_is_one_sentence(tmp_path: Path) -> None:
    done = _run("sys.exit(main(['train', '--steps', '10']))", tmp_path)
    assert done.returncode == 1, done.stderr
    assert (
        done.stderr.strip().splitlines() == [done.stderr.strip().splitlines()[0]]
        and "needs the rl extra (pip install 'ldlf[rl]')" in done.stderr
    )


def test_the_core_dependencies_are_lark_and_numpy() -> None:
    text = (ROOT / "pyproject.toml").read_text()
    core = text.split("dependencies = [", 1)[1].split("]", 1)[0]
    names = sorted(
        line.strip().strip('",').split(">")[0].split("=")[0]
        for line in core.splitlines()
        if line.strip().startswith('"')
    )
    assert names == ["lark", "numpy"]
