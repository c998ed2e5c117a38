"""ldlf: LTLf and LDLf on finite traces -- syntax, semantics and transformations.

Example:
    >>> import ldlf
    >>> f = ldlf.parse("F(a & X b)")
    >>> ldlf.evaluate(f, [{"a"}, {"b"}])
    True
"""

from ldlf.atoms import atoms
from ldlf.errors import (
    AutomatonError,
    ConfigError,
    LdlfError,
    ParseError,
    SourceError,
    SpecError,
    StateLimitError,
)
from ldlf.formula import FACTORY, Formula, Prop, Regex
from ldlf.nnf import to_nnf
from ldlf.printer import to_str
from ldlf.reader import parse
from ldlf.semantics import evaluate
from ldlf.spec import RewardSpec, load_spec
from ldlf.translate import to_ldlf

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
