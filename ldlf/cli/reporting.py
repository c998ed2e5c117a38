"""How the command line ends: exit statuses, and the wording of every error it reports.

Bad input (a project error, :class:`~ldlf.errors.LdlfError`, or an :class:`OSError` about a
file) is a message and exit status 1.  Anything else escaping a subcommand is a bug in ldlf:
:func:`report_bug` shows its traceback and asks for a report (exit status 70).  Library
messages speak of parameters (``max_states``); this is where they become the flags of the
command line (``--max-states``).
"""

from __future__ import annotations

import traceback
from typing import TextIO

from ldlf.errors import ConfigError, LdlfError, SourceError, StateLimitError

__all__ = [
    "EXIT_OK",
    "EXIT_BAD_INPUT",
    "EXIT_USAGE",
    "EXIT_BUG",
    "BUG_HINT",
    "flag_of",
    "format_error",
    "error_message",
    "printable",
    "report_bug",
]

#: success; bad input (nothing half-written); bad usage (argparse)
EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE = 0, 1, 2
#: an unexpected exception: a bug (``EX_SOFTWARE`` of BSD's sysexits.h)
EXIT_BUG = 70
BUG_HINT = "this is a bug in ldlf, not in your input: please report it with the traceback above"


def flag_of(name: str) -> str:
    """The flag that sets a library parameter or config field: ``num_envs`` -> ``--num-envs``.

    Example:
        >>> flag_of("max_states")
        '--max-states'
    """
    return "--" + name.replace("_", "-")


def printable(text: str) -> str:
    r"""``text`` with every control or unprintable character escaped, line breaks kept.

    Messages echo what the user gave (file names, fields of a damaged file, formula text);
    a raw NUL, escape sequence or lone surrogate in them would garble the terminal or make
    the message unwritable, so each such character is shown as its Python escape.

    Example:
        >>> printable("runs/a\x00b: bad\nnext line \x1b[31m \udcff")
        'runs/a\\x00b: bad\nnext line \\x1b[31m \\udcff'
    """
    if text.replace("\n", "").isprintable():
        return text
    return "".join(c if c == "\n" or c.isprintable() else repr(c)[1:-1] for c in text)


def format_error(err: SourceError, *, excerpt: bool = True) -> str:
    """``FILE:LINE:COL: message``, followed by the offending line and a caret.

    An error without a position (e.g. an unreadable file) is just its message.

    Example:
        >>> from ldlf.errors import ParseError
        >>> print(format_error(ParseError("expected a formula, found ')'", line=1, column=6,
        ...                               source_line="G(a ->)", filename="g.ltlf")))
        g.ltlf:1:6: expected a formula, found ')'
            G(a ->)
                 ^
    """
    return printable(err.render(excerpt=excerpt))


def error_message(e: LdlfError | OSError) -> str:
    """The text the command line prints for bad input ``e`` (without the command's name).

    Example:
        >>> error_message(StateLimitError("expected at most 2 states"))
        'expected at most 2 states (raise --max-states)'
        >>> error_message(ConfigError("expected num_envs >= 1", fields=["num_envs"]))
        'expected --num-envs >= 1'
        >>> error_message(FileNotFoundError(2, "No such file or directory", "g.ltlf"))
        'g.ltlf: No such file or directory'
    """
    if isinstance(e, StateLimitError):
        text = e.hint(flag_of("max_states"))
    elif isinstance(e, ConfigError):
        text = e.naming(flag_of)
    elif isinstance(e, SourceError):
        text = e.render()
    elif isinstance(e, OSError):
        text = e.strerror or str(e)
        text = f"{e.filename}: {text}" if e.filename else text
    else:
        text = str(e)
    return printable(text)


def report_bug(command: str, err: TextIO) -> int:
    """Print the traceback of the exception being handled and the hint; :data:`EXIT_BUG`."""
    traceback.print_exc(file=err)
    print(f"ldlf {command}: {BUG_HINT}", file=err)
    return EXIT_BUG
