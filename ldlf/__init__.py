"""ldlf: LTLf and LDLf on finite traces -- syntax, semantics and transformations.

Example:
    >>> import ldlf
    >>> f = ldlf.parse("F(a & X b)")
    >>> ldlf.evaluate(f, [{"a"}, {"b"}])
    True
"""

from pathlib import Path as _Path

# The installed package holds ``ldlf.automata``, ``ldlf.rl`` and ``ldlf.grammar`` as
# sub-folders (pyproject.toml maps the repository's top-level folders there).  Run from a
# source checkout, those layers sit beside this folder: look for them there too.
_checkout = _Path(__file__).resolve().parent.parent
if (_checkout / "pyproject.toml").is_file() and (_checkout / "automata").is_dir():
    __path__.append(str(_checkout))  # noqa: F821 (the package's own search path)

from ldlf.atoms import atoms  # noqa: E402
from ldlf.errors import (  # noqa: E402
    AutomatonError,
    ConfigError,
    LdlfError,
    ParseError,
    SourceError,
    SpecError,
    StateLimitError,
)
from ldlf.formula import FACTORY, Formula, Prop, Regex  # noqa: E402
from ldlf.nnf import to_nnf  # noqa: E402
from ldlf.printer import to_str  # noqa: E402
from ldlf.reader import parse  # noqa: E402
from ldlf.semantics import evaluate  # noqa: E402
from ldlf.spec import RewardSpec, load_spec  # noqa: E402
from ldlf.translate import to_ldlf  # noqa: E402

__all__ = [
    "AutomatonError",
    "ConfigError",
    "LdlfError",
    "ParseError",
    "SourceError",
    "SpecError",
    "StateLimitError",
    "FACTORY",
    "Formula",
    "Prop",
    "Regex",
    "atoms",
    "evaluate",
    "load_spec",
    "parse",
    "RewardSpec",
    "to_ldlf",
    "to_nnf",
    "to_str",
]
