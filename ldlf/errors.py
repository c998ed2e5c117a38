"""The exception tree of the project: one root, specific errors beneath, all with source spans."""

from __future__ import annotations

__all__ = [
    "LdlfError",
    "SourceError",
    "ParseError",
    "SpecError",
    "AutomatonError",
    "MixedReadingError",
    "ConfigError",
]


class LdlfError(Exception):
    """Root of every error raised by ldlf, automata and rl on bad input."""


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
        super().__init__(self._render())

    def located(self) -> str:
        """``FILE:LINE:COL: message`` (``<string>`` when there is no file)."""
        where = self.filename if self.filename is not None else "<string>"
        return f"{where}:{self.line}:{self.column}: {self.message}"

    def excerpt(self) -> str:
        """The offending line with a caret under the column (empty if unknown)."""
        if not self.source_line:
            return ""
        text = self.source_line.expandtabs(1).rstrip("\n")
        return f"    {text}\n    {' ' * max(self.column - 1, 0)}^"

    def _render(self) -> str:
        head = self.located() if self.line else self.message
        ex = self.excerpt()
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


class MixedReadingError(LdlfError, ValueError):
    """A formula built through the factory that mixes past (PPLTL) and future operators.

    Parsed text reports the same as a located :class:`ParseError`.
    """


class ConfigError(LdlfError, ValueError):
    """A setting or argument out of range or inconsistent (e.g. a training config value)."""
