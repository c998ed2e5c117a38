"""ldlf.cli.reporting: library parameters become flags; OSErrors name their file."""

from __future__ import annotations

import pytest

from ldlf import automata
from ldlf.cli.reporting import error_message
from ldlf.errors import AutomatonError, ParseError, StateLimitError


def test_the_library_names_the_parameter_and_the_cli_the_flag() -> None:
    with pytest.raises(StateLimitError) as info:
        automata.compile("F a & F b & F c", max_states=2)
    e = info.value
    assert isinstance(e, AutomatonError)
    assert str(e).endswith("(raise max_states)") and "--" not in str(e)
    assert error_message(e).endswith("(raise --max-states)")


def test_monolithic_construction_limit_too() -> None:
    with pytest.raises(StateLimitError) as info:
        automata.compile("F(p1 & X(X(X last)))", max_states=2, strategy="monolithic")
    assert error_message(info.value).endswith("(raise --max-states)")


def test_source_errors_are_located_with_an_excerpt() -> None:
    e = ParseError("expected a formula", line=1, column=3, source_line="a &", filename="f")
    assert error_message(e) == "f:1:3: expected a formula\n    a &\n      ^"


def test_os_errors() -> None:
    assert error_message(FileNotFoundError(2, "No such file or directory", "g")) == (
        "g: No such file or directory"
    )
    assert error_message(OSError("disk on fire")) == "disk on fire"
