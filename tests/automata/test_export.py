"""Exports: DOT text, JSON text, and images through Graphviz (skipped without ``dot``)."""

from __future__ import annotations

import json
import re
import shutil

import pytest
from oracle_automata import letters

from ldlf import AutomatonError, automata, evaluate, parse
from ldlf.automata.export import render, to_dot, to_json

EDGE = re.compile(r'^\s*(\d+) -> (\d+) \[label="((?:[^"\\]|\\.)*)"\];$')
NODE = re.compile(r"^\s*(\d+) \[shape=(circle|doublecircle)\];$")


def dot_edges(dot: str) -> list[tuple[int, int, str]]:
    out = []
    for line in dot.splitlines():
        m = EDGE.match(line)
        if m:
            out.append((int(m[1]), int(m[2]), m[3].replace('\\"', '"').replace("\\\\", "\\")))
    return out


def dot_nodes(dot: str) -> dict[int, str]:
    return {int(m[1]): m[2] for line in dot.splitlines() if (m := NODE.match(line))}


# --- DOT ------------------------------------------------------------------------------------
def test_dot_shape() -> None:
    dfa = automata.compile("a U b")
    dot = dfa.to_dot()
    assert dot == to_dot(dfa)
    assert dot.startswith('digraph "dfa" {') and dot.rstrip().endswith("}")
    assert "__start -> 0;" in dot
    nodes = dot_nodes(dot)
    assert sorted(nodes) == list(dfa.states)
    assert {q for q, shape in nodes.items() if shape == "doublecircle"} == set(dfa.accepting)
    edges = dot_edges(dot)
    assert sorted((q, t, g) for q, t, g in edges) == sorted(
        (q, t, g) for q in dfa.states for g, t in dfa.transitions(q)
    )
    assert (0, 0, "a & !b") in edges


def test_dot_guards_are_quoted_and_escaped() -> None:
    dfa = automata.compile('F "say \\"hi\\"" & G("back\\\\slash" -> F done)')
    dot = dfa.to_dot(name='my "dfa"')
    assert dot.startswith('digraph "my \\"dfa\\"" {')
    guards = [g for _, _, g in dot_edges(dot)]
    assert len(guards) == dfa.num_transitions  # every edge line parsed back
    for q in dfa.states:
        for g, _ in dfa.transitions(q):
            assert g in guards


def test_dot_hide_sink() -> None:
    dfa = automata.compile("G(a -> X b)")
    (sink,) = dfa.sinks
    full, hidden = dfa.to_dot(), dfa.to_dot(hide_sink=True)
    assert sink in dot_nodes(full) and sink not in dot_nodes(hidden)
    assert any(t == sink for _, t, _ in dot_edges(full))
    assert all(sink not in (q, t) for q, t, _ in dot_edges(hidden))
    assert len(dot_nodes(hidden)) == dfa.num_states - 1
    # an automaton without a sink is unchanged
    no_sink = automata.compile("G F a")
    assert no_sink.to_dot(hide_sink=True) == no_sink.to_dot()


def test_dot_of_empty_language_with_hidden_sink() -> None:
    dot = automata.compile("ff").to_dot(hide_sink=True)
    assert dot_nodes(dot) == {} and dot_edges(dot) == []
    assert "__start" in dot


# --- JSON -----------------------------------------------------------------------------------
def test_json_round_trip_means_the_automaton() -> None:
    f = parse('G(req -> F grant) & "x y" U done')
    dfa = automata.compile(f)
    data = json.loads(dfa.to_json())
    assert dfa.to_json() == to_json(dfa)
    assert data["atoms"] == list(dfa.atoms)
    assert data["initial"] == 0
    assert data["accepting"] == sorted(dfa.accepting)
    assert data["num_states"] == dfa.num_states
    # rebuild the automaton from the JSON alone and compare on every letter
    by_source: dict[int, list[tuple[str, int]]] = {}
    for edge in data["transitions"]:
        assert set(edge) == {"source", "guard", "target"}
        by_source.setdefault(edge["source"], []).append((edge["guard"], edge["target"]))
    assert sorted(by_source) == list(dfa.states)
    for q, edges in by_source.items():
        for x in letters(dfa.atoms):
            holding = [t for g, t in edges if evaluate(parse(g), [x])]
            assert holding == [dfa.step(q, x)]


def test_json_of_one_state() -> None:
    data = json.loads(automata.compile("tt").to_json())
    assert data == {
        "atoms": [],
        "initial": 0,
        "accepting": [0],
        "num_states": 1,
        "transitions": [{"source": 0, "guard": "true", "target": 0}],
    }


# --- render ---------------------------------------------------------------------------------
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' not installed")


@needs_dot
def test_render_svg_and_png() -> None:
    dot = automata.compile("F(a & X b)").to_dot()
    svg = render(dot, "svg")
    assert svg.lstrip().startswith(b"<?xml") or b"<svg" in svg[:400]
    assert b"</svg>" in svg
    png = render(dot, "png")
    assert png.startswith(b"\x89PNG\r\n\x1a\n")


@needs_dot
def test_render_reports_graphviz_failure() -> None:
    with pytest.raises(AutomatonError, match="Graphviz failed"):
        render("digraph { this is not dot", "svg")


def test_render_without_graphviz(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    with pytest.raises(AutomatonError, match="expected Graphviz 'dot'"):
        render("digraph {}", "svg")
