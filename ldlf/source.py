"""Source text: what a line is, and reading a text file with located decoding errors.

Every position the project reports (formula text, spec files, map files, the excerpts under
error messages) counts lines with :func:`source_lines`, and every text file is read with
:func:`read_source`, so a bad byte is reported like a bad character: file, line, column.
"""

from __future__ import annotations

import re
from pathlib import Path

from ldlf.errors import SourceError

__all__ = ["source_lines", "decode_source", "read_source", "check_unicode", "SURROGATE"]

#: a lone surrogate: not a Unicode character, so not encodable as UTF-8.  Python decodes
#: the undecodable bytes of command-line arguments and of the standard input as U+DC80..U+DCFF
#: ("surrogateescape"); such a character in text means a byte that is not UTF-8.
SURROGATE = re.compile("[\ud800-\udfff]")


def source_lines(text: str) -> list[str]:
    r"""The lines of a source text, as every position in this project counts them.

    A line ends at ``"\n"`` only (a ``"\r"`` just before it is part of the line break);
    form feed, vertical tab, a lone ``"\r"``, U+2028 and the other characters that
    :meth:`str.splitlines` breaks at are ordinary characters of a line, as they are for the
    parser (Lark counts ``"\n"``).  A final line break does not start an
    empty line.  The formula reader, the spec and map loaders and the excerpts of errors
    all use this definition, so a reported line and column always point at the character.

    Example:
        >>> source_lines("a\x0c&\r\nb\u2028c\n")
        ['a\x0c&', 'b\u2028c']
    """
    lines = text.split("\n")
    if lines and not lines[-1]:
        lines.pop()  # the final line break
    return [line.removesuffix("\r") for line in lines]


def decode_source(data: bytes, filename: str | None, error: type[SourceError] = SourceError) -> str:
    r"""``data`` as UTF-8 text, a leading byte-order mark dropped.

    Raises:
        SourceError: (or ``error``) the bytes are not UTF-8; located at the line and
            column of the first bad byte, with that line (bad bytes shown as U+FFFD).

    Example:
        >>> decode_source(b"\xef\xbb\xbfa\n", None)
        'a\n'
        >>> decode_source(b"ok\nb\xffd\n", "m.txt")
        Traceback (most recent call last):
        ...
        ldlf.errors.SourceError: m.txt:2:2: expected UTF-8 text, found the byte 0xff (the file ...
        ...
    """
    data = data.removeprefix(b"\xef\xbb\xbf")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        start = data.rfind(b"\n", 0, e.start) + 1
        end = data.find(b"\n", e.start)
        line = data[start : len(data) if end < 0 else end].decode("utf-8", errors="replace")
        raise error(
            f"expected UTF-8 text, found the byte 0x{data[e.start]:02x} (the file is not UTF-8)",
            line=data.count(b"\n", 0, e.start) + 1,
            column=len(data[start : e.start].decode("utf-8")) + 1,
            source_line=line.removesuffix("\r"),
            filename=filename,
        ) from None


def check_unicode(text: str, filename: str | None, error: type[SourceError] = SourceError) -> None:
    r"""Raise ``error`` at the first lone surrogate of ``text`` (text that UTF-8 cannot encode).

    A surrogate in U+DC80..U+DCFF is reported as the byte it stands for, as
    :func:`decode_source` reports a bad byte of a file.

    Example:
        >>> check_unicode("F a", None)
        >>> check_unicode("F \udcff", "<formula>")
        Traceback (most recent call last):
        ...
        ldlf.errors.SourceError: <formula>:1:3: expected UTF-8 text, found the byte 0xff (the ...
        ...
    """
    m = SURROGATE.search(text)
    if m is None:
        return
    code = ord(m.group())
    found = (
        f"the byte 0x{code - 0xDC00:02x} (the text is not UTF-8)"
        if 0xDC80 <= code <= 0xDCFF
        else f"the lone surrogate U+{code:04X} (not a Unicode character)"
    )
    start = text.rfind("\n", 0, m.start()) + 1
    end = text.find("\n", m.start())
    line = text[start : len(text) if end < 0 else end]
    raise error(
        f"expected UTF-8 text, found {found}",
        line=text.count("\n", 0, m.start()) + 1,
        column=m.start() - start + 1,
        source_line=SURROGATE.sub("\ufffd", line).removesuffix("\r"),
        filename=filename,
    )


def read_source(path: str | Path, error: type[SourceError] = SourceError) -> str:
    """The text of the file ``path`` (UTF-8, byte-order mark dropped).

    Raises:
        OSError: the file cannot be read.
        SourceError: (or ``error``) the file is not UTF-8, located at the first bad byte.
    """
    return decode_source(Path(path).read_bytes(), str(path), error)
