"""What every reader of automaton text shares: located errors, strict numbers, a state limit.

The readers (:func:`~ldlf.automata.mona.from_mona`, :func:`~ldlf.automata.edges.from_json`,
:func:`~ldlf.automata.reward_machine.read_rm`) take text from files nobody vouches for.  Each
reports a malformed input as one :class:`~ldlf.errors.AutomatonTextError` naming the file and
the line, reads numbers as plain ASCII digits of bounded length (never ``int()``'s Unicode
digits, underscores or 5000-digit values), and allocates for a number of states only once
the text has shown it holds that many (each state of a complete automaton has a line or an
entry of its own) and it is within ``max_states``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ldlf.errors import AutomatonTextError, StateLimitError

__all__ = ["DEFAULT_MAX_STATES", "MAX_DIGITS", "Located"]

#: the default ``max_states`` of the readers: far above what a user writes by hand, far
#: below what would exhaust memory (a state costs a few hundred bytes once read)
DEFAULT_MAX_STATES = 1_000_000
#: numbers in automaton text have at most this many digits (states, rows, variables)
MAX_DIGITS = 18
_INT = re.compile(rf"-?[0-9]{{1,{MAX_DIGITS}}}\Z")


@dataclass(frozen=True)
class Located:
    """Errors and numbers located in one text: its file name (None for a string)."""

    filename: str | None

    def error(self, message: str, line: int = 0) -> AutomatonTextError:
        """The error ``message`` at ``line`` (0: the text as a whole)."""
        return AutomatonTextError(message, line=line, filename=self.filename)

    def integer(
        self, token: str, what: str, line: int, *, low: int | None = None, high: int | None = None
    ) -> int:
        """``token`` as an integer in ``low..high`` (inclusive bounds, None for none).

        Raises:
            AutomatonTextError: not ``-?[0-9]+`` of at most :data:`MAX_DIGITS` digits, or
                out of range; the message names ``what`` and the line.
        """
        if not _INT.match(token):
            shown = token if len(token) <= 40 else token[:40] + "…"
            raise self.error(
                f"expected {what} (a number of at most {MAX_DIGITS} ASCII digits), "
                f"actually: {shown!r}",
                line,
            )
        value = int(token)
        if (low is not None and value < low) or (high is not None and value > high):
            bound = (
                f"in {low}..{high}"
                if low is not None and high is not None
                else f"at least {low}"
                if low is not None
                else f"at most {high}"
            )
            raise self.error(f"expected {what} {bound}, actually: {value}", line)
        return value

    def states(self, n: int, room: int, max_states: int, what: str, line: int) -> None:
        """Check a declared number of states before anything is allocated for it.

        Args:
            n: the number the text declares.
            room: how many states the text can describe (its lines or entries).
            max_states: the caller's limit.
            what: the declaration, for the message.
            line: where it is.

        Raises:
            AutomatonTextError: ``n`` is below 1 or above ``room``.
            StateLimitError: ``n`` is above ``max_states``.
        """
        if n < 1:
            raise self.error(f"expected at least 1 state in {what}, actually: {n}", line)
        if n > room:
            raise self.error(
                f"expected {what} to be at most the {room} states the text describes "
                f"(each state needs its own transitions), actually: {n}",
                line,
            )
        if n > max_states:
            where = f"{self.filename}:{line}: " if self.filename else ""
            raise StateLimitError(
                f"{where}expected at most {max_states} states, but {what} declares {n}"
            )
