"""Reward-specification files: one named formula with a reward per line.

The format (docs/design.md, "Reward specification files")::

    # Sapientino: visit red, then green, then blue
    rgb:   F(red & F(green & F blue))      @ 1.0
    safe:  G !lava                         @ -1.0

Each line is ``[name:] formula [@ reward]``; blank lines and ``#`` comments are ignored; a
missing name is ``line<N>`` and a missing reward ``1.0``; names are unique within a file.
The reader reports *every* error of a file (:func:`check_spec`), each located at its file
line and column, so that ``ldlf check`` can list them all at once.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ldlf.errors import ParseError, SourceError, SpecError
from ldlf.formula import Formula
from ldlf.reader import parse
from ldlf.source import read_source, source_lines

__all__ = [
    "RewardSpec",
    "load_spec",
    "parse_spec",
    "check_spec",
    "scan_spec",
    "read_spec_text",
    "DEFAULT_REWARD",
]

#: the reward of a line without ``@ reward``
DEFAULT_REWARD = 1.0
# the number syntax of the grammar's REWARD terminal, ASCII digits only (no nan, inf, '1_000',
# nor "１" -- float() would take fullwidth and other Unicode digits)
_NUMBER = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?\Z")
# a name is an identifier and ':' at the start of the line (':' occurs nowhere in formulas);
# it is taken here rather than by the grammar's lexer, so that every identifier -- keywords
# such as ``end`` or ``last`` included -- can name a goal
_LABEL = re.compile(r"[ \t]*([A-Za-z_][A-Za-z0-9_\-]*)[ \t]*:")


@dataclass(frozen=True)
class RewardSpec:
    """One temporal goal: a named formula and the reward for satisfying it.

    Attributes:
        name: unique within its file (``line<N>`` when the line gives none).
        formula: the parsed formula.
        reward: a finite number.
        line: the 1-based line of the file it comes from (0 when built in code).

    Example:
        >>> from ldlf import parse
        >>> RewardSpec("goal", parse("F a"), 2.0).reward
        2.0
    """

    name: str
    formula: Formula
    reward: float = DEFAULT_REWARD
    line: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise TypeError(f"expected a non-empty name (str), actually: {self.name!r}")
        if not isinstance(self.formula, Formula):
            raise TypeError(
                "expected formula as an ldlf Formula (use ldlf.parse), actually: "
                f"{type(self.formula).__name__}"
            )
        if isinstance(self.reward, bool) or not isinstance(self.reward, int | float):
            raise TypeError(f"expected reward as a number, actually: {self.reward!r}")
        if not math.isfinite(self.reward):
            raise ValueError(f"expected a finite reward, actually: {self.reward!r}")
        object.__setattr__(self, "reward", float(self.reward))


def _split_reward(line: str) -> tuple[int, int]:
    """Index of the ``@`` that starts the reward (-1 if none) and where a comment starts.

    ``@`` and ``#`` inside quoted atom names do not count; ``@`` occurs nowhere else in the
    formula syntax, so the first one outside quotes and comments separates the reward.
    """
    at = -1
    quoted = False
    i = 0
    while i < len(line):
        ch = line[i]
        if quoted:
            if ch == "\\":
                i += 1
            elif ch == '"':
                quoted = False
        elif ch == '"':
            quoted = True
        elif ch == "#":
            return at, i
        elif ch == "@" and at < 0:
            at = i
        i += 1
    return at, len(line)


def _reward(line: str, lineno: int, at: int, stop: int, filename: str | None) -> float | SpecError:
    raw = line[at + 1 : stop]
    text = raw.strip()
    column = at + 2 + (len(raw) - len(raw.lstrip()))  # 1-based column of the reward text
    if not text:
        return SpecError(
            "expected a reward (a number such as 1.0 or -0.5) after '@', found the end of the line",
            line=lineno,
            column=at + 2,
            source_line=line,
            filename=filename,
        )
    if not _NUMBER.match(text):
        return SpecError(
            f"expected a reward (a number such as 1.0 or -0.5), found {text!r}",
            line=lineno,
            column=column,
            source_line=line,
            filename=filename,
        )
    value = float(text)
    if not math.isfinite(value):
        return SpecError(
            f"expected a finite reward, found {text!r} (too large)",
            line=lineno,
            column=column,
            source_line=line,
            filename=filename,
        )
    return value


def _formula(
    line: str, label: re.Match[str] | None, at: int, lineno: int, filename: str | None
) -> Formula | ParseError:
    """The formula of a line: between the name (if any) and the ``@`` (if any)."""
    # blanking the name out keeps the columns of the parser's errors those of the line
    body = line if label is None else " " * label.end() + line[label.end() :]
    try:
        return parse(body[:at] if at >= 0 else body)
    except ParseError as e:
        message = e.message
        if at >= 0 and e.column == at + 1 and message.endswith(", found end of input"):
            # the formula stops at the '@': say so rather than "end of input"
            message = message.removesuffix("end of input") + "'@'"
        return ParseError(
            message, line=lineno + e.line - 1, column=e.column, source_line=line, filename=filename
        )


def _scan(text: str, filename: str | None) -> tuple[list[RewardSpec], list[SourceError]]:
    specs: list[RewardSpec] = []
    errors: list[SourceError] = []
    first_line: dict[str, int] = {}
    for lineno, line in enumerate(source_lines(text), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        at, stop = _split_reward(line)
        reward: float | SpecError = DEFAULT_REWARD
        if at >= 0:
            reward = _reward(line, lineno, at, stop, filename)
        label = _LABEL.match(line)
        formula = _formula(line, label, at, lineno, filename)
        if isinstance(formula, ParseError):
            errors.append(formula)
        if isinstance(reward, SpecError):
            errors.append(reward)
        if isinstance(formula, ParseError):
            continue
        name = label.group(1) if label is not None else f"line{lineno}"
        if name in first_line:
            column = label.start(1) + 1 if label is not None else len(line) - len(line.lstrip()) + 1
            errors.append(
                SpecError(
                    f"expected a unique name, found {name!r} again (first "
                    f"defined on line {first_line[name]})",
                    line=lineno,
                    column=column,
                    source_line=line,
                    filename=filename,
                )
            )
            continue
        first_line[name] = lineno
        if not isinstance(reward, SpecError):
            specs.append(RewardSpec(name, formula, reward, lineno))
    errors.sort(key=lambda e: (e.line, e.column))
    return specs, errors


def scan_spec(text: str, filename: str | None = None) -> tuple[list[RewardSpec], list[SourceError]]:
    r"""The goals of the valid lines and every error of a spec file's text.

    Example:
        >>> specs, errors = scan_spec("a: F x\nb: G (\n")
        >>> [s.name for s in specs], [e.located() for e in errors]
        (['a'], ['<string>:2:7: expected a formula, found end of input'])
    """
    return _scan(text, filename)


def check_spec(text: str, filename: str | None = None) -> list[SourceError]:
    r"""Every error of a spec file's text, in file order (empty when the text is valid).

    Args:
        text: the contents of a spec file.
        filename: named in the errors when given.

    Returns:
        :class:`~ldlf.errors.ParseError` for malformed formulas and
        :class:`~ldlf.errors.SpecError` for bad rewards and duplicate names, each with its
        file line and column.

    Example:
        >>> [e.located() for e in check_spec("a @ 1\nb @ x\na: c", "goals.ltlf")]
        ["goals.ltlf:2:5: expected a reward (a number such as 1.0 or -0.5), found 'x'"]
    """
    return _scan(text, filename)[1]


def parse_spec(text: str, filename: str | None = None) -> list[RewardSpec]:
    r"""Parse the text of a spec file.

    Args:
        text: the contents of a spec file.
        filename: named in the error when given.

    Returns:
        The goals in file order.

    Raises:
        ParseError: a formula is malformed (the first error of the file).
        SpecError: a reward is malformed or a name is repeated (the first error of the file).

    Example:
        >>> [(s.name, str(s.formula), s.reward) for s in parse_spec("g: F a @ 2\nG !b")]
        [('g', 'F a', 2.0), ('line2', 'G !b', 1.0)]
    """
    specs, errors = _scan(text, filename)
    if errors:
        raise errors[0]
    return specs


def read_spec_text(path: str | Path) -> str:
    """The text of a spec file, as UTF-8 (a leading byte-order mark is dropped).

    Raises:
        SpecError: the file is missing or unreadable (the message names it), or not UTF-8
            (located at the first bad byte).

    Example:
        >>> read_spec_text("no/such/goals.ltlf")
        Traceback (most recent call last):
        ...
        ldlf.errors.SpecError: cannot read spec file 'no/such/goals.ltlf': No such file or directory
    """
    try:
        return read_source(path, SpecError)
    except OSError as e:
        raise SpecError(
            f"cannot read spec file '{path}': {e.strerror or e}", filename=str(path)
        ) from None


def load_spec(path: str | Path) -> list[RewardSpec]:
    r"""Read a spec file (see the module docstring for the format).

    Args:
        path: the file.

    Returns:
        The goals in file order.

    Raises:
        SpecError: the file cannot be read, or a reward or a name is wrong.
        ParseError: a formula is malformed.  Only the first error is raised; use
            :func:`check_spec` (or ``ldlf check``) to see all of them.

    Example:
        >>> import pathlib, tempfile
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "goals.ltlf"
        >>> _ = p.write_text("rgb: F(red & F(green & F blue)) @ 1.0\nsafe: G !lava @ -1\n")
        >>> [(s.name, s.reward, s.line) for s in load_spec(p)]
        [('rgb', 1.0, 1), ('safe', -1.0, 2)]
    """
    return parse_spec(read_spec_text(path), filename=str(path))
