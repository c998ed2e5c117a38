"""ldlf: LTLf and LDLf on finite traces -- syntax, semantics and transformations.

Example:
    >>> import ldlf
    >>> f = ldlf.parse("F(a & X b)")
    >>> ldlf.evaluate(f, [{"a"}, {"b"}])
    True
"""

from ldlf.errors import AutomatonError, LdlfError, ParseError, SourceError, SpecError
from ldlf.formula import FACTORY, Formula, Prop, Regex
from ldlf.nnf import to_nnf
from ldlf.printer import to_str
from ldlf.reader import parse
from ldlf.translate import to_ldlf

__all__ = [
    "AutomatonError", "LdlfError", "ParseError", "SourceError", "SpecError",
    "FACTORY", "Formula", "Prop", "Regex", "parse", "to_str", "to_nnf", "to_ldlf",
]
from ldlf.semantics import evaluate  # noqa: E402

__all__ += ["evaluate"]
from ldlf.spec import RewardSpec, load_spec  # noqa: E402

__all__ += ["RewardSpec", "load_spec"]
from ldlf.atoms import atoms  # noqa: E402

__all__ += ["atoms"]
