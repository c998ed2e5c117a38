"""The exception tree of the project: one root, specific errors beneath, all with source spans."""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence

__all__ = [
    "LdlfError",
    "SourceError",
    "ParseError",
    "SpecError",
    "AutomatonError",
    "AutomatonTextError",
    "MixedReadingError",
    "StateLimitError",
    "ConfigError",
]


class LdlfError(Exception):
    """Root of every error raised by ldlf, automata and rl on bad input.

    Anything else escaping the library is a bug: the command line shows its traceback.
    """


class SourceError(LdlfError, ValueError):
    """An error located in a piece of source text.

    Attributes:
        message: what was expected and what was found, without location.
        line: 1-based line number (0 when unknown).
        column: 1-based column number (0 when unknown).
        source_line: the text of the offending line ("" when unknown).
        filename: the file the text came from, or None for a string.
    """

    def __init__(
        self,
        message: str,
        *,
        line: int = 0,
        column: int = 0,
        source_line: str = "",
        filename: str | None = None,
    ) -> None:
        self.message = message
        self.line = line
        self.column = column
        self.source_line = source_line
        self.filename = filename
        super().__init__(self.render())

    def located(self) -> str:
        """``FILE:LINE:COL: message`` (``<string>`` when there is no file, no COL if unknown)."""
        where = self.filename if self.filename is not None else "<string>"
        column = f"{self.column}:" if self.column else ""
        return f"{where}:{self.line}:{column} {self.message}"

    def excerpt(self) -> str:
        """The offending line with a caret under the column (empty if unknown)."""
        if not self.source_line:
            return ""
        # one cell per character, so the caret stays under the column: a tab, a form feed or
        # any other unprintable character is shown as a space
        line = self.source_line.rstrip("\n")
        text = line if line.isprintable() else "".join(c if c.isprintable() else " " for c in line)
        return f"    {text}\n    {' ' * max(self.column - 1, 0)}^"

    def render(self, *, excerpt: bool = True) -> str:
        """The message as reported: ``FILE:LINE:COL: message``, the line and a caret below.

        An error without a position (e.g. an unreadable file) is just its message.

        Example:
            >>> e = ParseError("expected a formula, found ')'", line=1, column=6,
            ...                source_line="G(a ->)", filename="g.ltlf")
            >>> print(e.render())
            g.ltlf:1:6: expected a formula, found ')'
                G(a ->)
                     ^
            >>> e.render(excerpt=False)
            "g.ltlf:1:6: expected a formula, found ')'"
        """
        head = self.located() if self.line else self.message
        ex = self.excerpt() if excerpt else ""
        return f"{head}\n{ex}" if ex else head

    def with_file(self, filename: str, line_offset: int = 0) -> SourceError:
        """A copy of this error attributed to ``filename``, its line shifted by ``line_offset``."""
        return type(self)(
            self.message,
            line=self.line + line_offset,
            column=self.column,
            source_line=self.source_line,
            filename=filename,
        )


class ParseError(SourceError):
    """Formula text that does not follow the grammar (or mixes levels, e.g. ``<F a>tt``)."""


class SpecError(SourceError):
    """A reward-specification file entry that is malformed (name, reward, duplicates)."""


class AutomatonError(LdlfError):
    """An automaton construction or operation that cannot be carried out (e.g. state limit)."""


class AutomatonTextError(AutomatonError, SourceError):
    """Automaton text (MONA, JSON, reward machine) that is malformed, located by file and line.

    Example:
        >>> str(AutomatonTextError("expected a number, actually: 'x'", line=3, filename="a.dfa"))
        "a.dfa:3: expected a number, actually: 'x'"
        >>> str(AutomatonTextError("expected a field 'atoms'", filename="a.json"))
        "a.json: expected a field 'atoms'"
    """

    def render(self, *, excerpt: bool = True) -> str:
        """As :meth:`SourceError.render`; without a line, ``FILE: message``."""
        if not self.line and self.filename is not None:
            return f"{self.filename}: {self.message}"
        return super().render(excerpt=excerpt)


class MixedReadingError(LdlfError, ValueError):
    """A formula built through the factory that mixes past (PPLTL) and future operators.

    Parsed text reports the same as a located :class:`ParseError`.
    """


class StateLimitError(AutomatonError):
    """A construction reached more states than its ``max_states`` parameter allows.

    The message names the parameter; a front end that exposes it under another name (the
    command line's ``--max-states``) words the hint with :meth:`hint`.

    Attributes:
        reason: what was expected and what was reached, without the hint.

    Example:
        >>> e = StateLimitError("expected at most 2 states, F a reached more")
        >>> str(e)
        'expected at most 2 states, F a reached more (raise max_states)'
        >>> e.hint("--max-states")
        'expected at most 2 states, F a reached more (raise --max-states)'
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(self.hint("max_states"))

    def hint(self, parameter: str) -> str:
        """The message with the hint to raise ``parameter``."""
        return f"{self.reason} (raise {parameter})"


class ConfigError(LdlfError, ValueError):
    """A constructor argument, goal list or option that is not valid.

    Raised where a value is checked before any work starts (environments, wrappers, goal
    lists, training configurations); the message says what was expected and what was given.
    It names the settings by their field names (``num_envs``); :attr:`fields` lists those
    names so that a front end can show its own (the command line's ``--num-envs``).

    Attributes:
        fields: the configuration fields the message names, in the message's words.

    Example:
        >>> e = ConfigError("expected num_envs >= 1, actually: 0", fields=["num_envs"])
        >>> e.naming(lambda f: "--" + f.replace("_", "-"))
        'expected --num-envs >= 1, actually: 0'
    """

    def __init__(self, *args: object, fields: Sequence[str] = ()) -> None:
        super().__init__(*args)
        self.fields = tuple(fields)

    def naming(self, name_of: Callable[[str], str]) -> str:
        """The message with every field of :attr:`fields` called ``name_of(field)``."""
        text = str(self)
        for f in sorted(self.fields, key=len, reverse=True):
            text = re.sub(rf"(?<![\w-]){re.escape(f)}(?![\w-])", name_of(f), text)
        return text
