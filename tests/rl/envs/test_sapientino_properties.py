"""Property tests on random maps: map text round trip, motion invariants, batch = single."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ldlf.rl.envs import (
    ContinuousDynamics,
    DiscreteDynamics,
    SapientinoCase,
    SapientinoVectorEnv,
    parse_map,
)
from ldlf.rl.envs.dynamics import Dynamics
from ldlf.rl.envs.maps import WALL, SapientinoMap

LEGEND = {"r": "red", "g": "green", "b": "blue"}


@st.composite
def maps(draw: st.DrawFn) -> SapientinoMap:
    """A random valid map of at most 7 x 5 cells."""
    w, h = draw(st.integers(1, 7)), draw(st.integers(1, 5))
    cells = draw(st.lists(st.sampled_from(".#..rgb "), min_size=w * h, max_size=w * h))
    start = draw(st.integers(0, w * h - 1))
    cells[start] = draw(st.sampled_from("S><v^"))
    used = [k for k in LEGEND if k in cells]
    legend = "".join(f"{k} = {LEGEND[k]}\n" for k in used)
    rows = ["".join(cells[r * w : (r + 1) * w]) for r in range(h)]
    return parse_map(legend + "---\n" + "\n".join(rows) + "\n")


dynamics_st = st.one_of(
    st.builds(
        DiscreteDynamics,
        turn_deg=st.sampled_from([90.0, 45.0, 30.0]),
        step=st.sampled_from([0.5, 1.0, 1.5]),
    ),
    st.builds(
        ContinuousDynamics,
        turn_deg=st.sampled_from([90.0, 30.0]),
        acceleration=st.sampled_from([0.1, 0.25]),
        min_velocity=st.sampled_from([0.0, -0.2]),
    ),
)


@settings(max_examples=60)
@given(maps())
def test_map_text_round_trip(m: SapientinoMap) -> None:
    again = parse_map(m.to_text())
    np.testing.assert_array_equal(again.cells, m.cells)
    assert (again.colors, again.start, again.heading) == (m.colors, m.start, m.heading)


@settings(max_examples=40)
@given(maps(), dynamics_st, st.data())
def test_robot_stays_on_free_cells_and_batch_matches(
    m: SapientinoMap, dynamics: Dynamics, data: st.DataObject
) -> None:
    n_envs, n_actions = 3, dynamics.num_actions
    actions = data.draw(
        st.lists(
            st.lists(st.integers(0, n_actions - 1), min_size=n_envs, max_size=n_envs), max_size=40
        )
    )
    singles = [SapientinoCase(m, dynamics=dynamics) for _ in range(n_envs)]
    batch = SapientinoVectorEnv(n_envs, m, dynamics=dynamics)
    obs_b, _ = batch.reset(seed=0)
    for i, env in enumerate(singles):
        obs, _ = env.reset(seed=0)
        np.testing.assert_array_equal(obs_b[i], obs)
    for step in actions:
        obs_b, _, _, _, info_b = batch.step(np.array(step))
        for i, env in enumerate(singles):
            obs, reward, terminated, truncated, info = env.step(step[i])
            assert env.observation_space.contains(obs)
            c, r = env.cell
            assert 0 <= c < m.width and 0 <= r < m.height and m.cells[r, c] != WALL
            assert (reward, terminated, truncated) == (0.0, False, False)
            np.testing.assert_array_equal(obs_b[i], obs)
            index = int(info_b["beep_color_index"][i])
            assert (m.colors[index] if index >= 0 else None) == info["beep_color"]
            if info["beep_color"] is not None:
                assert m.cells[r, c] == m.color_of(info["beep_color"])
