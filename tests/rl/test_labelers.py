"""Labelers: FunctionLabeler, InfoKeyLabeler, UnionLabeler, IndexLabeler, and their use in
the wrapper (resets reach composed labelers)."""

from __future__ import annotations

import numpy as np
import pytest

from ldlf.rl import FunctionLabeler, IndexLabeler, InfoKeyLabeler, TemporalGoalWrapper, UnionLabeler
from ldlf.rl.envs import SapientinoCase, SapientinoVectorEnv


def test_function_labeler_converts_and_resets() -> None:
    resets: list[int] = []
    lab = FunctionLabeler(
        lambda obs, info: ["a", "b"] if obs else (), reset=lambda: resets.append(1)
    )
    assert lab(1, {}) == {"a", "b"} and lab(0, {}) == set()
    lab.reset()
    FunctionLabeler(lambda o, i: set()).reset()  # no hook: nothing happens
    assert resets == [1]
    with pytest.raises(
        TypeError,
        match=r"expected fn callable as fn\(obs, info\), "
        r"actually: str",
    ):
        FunctionLabeler("red")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="expected reset callable or None, actually: int"):
        FunctionLabeler(lambda o, i: set(), reset=3)  # type: ignore[arg-type]


def test_info_key_labeler() -> None:
    lab = InfoKeyLabeler("seen")
    assert lab(None, {"seen": "red"}) == {"red"}
    assert lab(None, {"seen": ("red", "lava")}) == {"red", "lava"}
    assert lab(None, {"seen": None}) == set() and lab(None, {}) == set()
    assert InfoKeyLabeler("seen", atoms={"red"})(None, {"seen": {"red", "lava"}}) == {"red"}
    with pytest.raises(
        TypeError,
        match=r"expected info\['seen'\] as an atom name, a set of "
        r"names or None, actually: int 3",
    ):
        lab(None, {"seen": 3})


def test_union_labeler_resets_each_part() -> None:
    resets: list[str] = []
    a = FunctionLabeler(lambda o, i: {"a"}, reset=lambda: resets.append("a"))
    b = FunctionLabeler(
        lambda o, i: {"b"} if i.get("b") else set(), reset=lambda: resets.append("b")
    )
    lab = UnionLabeler(a, InfoKeyLabeler("c"), b)
    assert lab(None, {"b": True, "c": "c"}) == {"a", "b", "c"}
    lab.reset()
    assert resets == ["a", "b"]
    env = TemporalGoalWrapper(SapientinoCase(), [("F b", 1.0)], lab)
    env.reset(seed=0)
    env.reset()
    assert resets == ["a", "b"] * 3
    with pytest.raises(ValueError, match="expected at least one labeler, actually: none"):
        UnionLabeler()
    with pytest.raises(TypeError, match="expected callable labelers, actually: int"):
        UnionLabeler(a, 3)  # type: ignore[arg-type]


def test_index_labeler_on_the_batched_env() -> None:
    vec = SapientinoVectorEnv(3)
    lab = IndexLabeler("beep_color_index", vec.map_colors)
    _, info = vec.reset(seed=0)
    assert lab(None, info).tolist() == [[False, False]] * 3
    assert lab.atoms == ("red", "green")
    m = lab(None, {"beep_color_index": np.array([1, -1, 0], dtype=np.int16)})
    assert m.dtype == bool and m.tolist() == [[False, True], [False, False], [True, False]]
    with pytest.raises(ValueError, match=r"expected indices in -1\.\.1, actually: min 0, max 2"):
        lab(None, {"beep_color_index": np.array([0, 2])})
    with pytest.raises(
        TypeError,
        match=r"expected info\['beep_color_index'\] as a 1-d "
        r"integer array, actually: float64",
    ):
        lab(None, {"beep_color_index": np.array([0.0])})
    with pytest.raises(
        ValueError,
        match=r"expected distinct atoms, at least one, "
        r"actually: \['a', 'a'\]",
    ):
        IndexLabeler("k", ["a", "a"])
