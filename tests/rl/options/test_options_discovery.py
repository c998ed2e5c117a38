"""Option discovery from bottlenecks on the four-rooms state graph."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from ldlf.errors import ConfigError
from ldlf.rl.envs.four_rooms import FourRoomsEnv
from ldlf.rl.options.discovery import (
    betweenness_bottlenecks,
    bottleneck_options,
    graph_partition,
    partition_bottlenecks,
    state_graph,
)
from ldlf.rl.options.hallway import hallway_options
from ldlf.rl.options.models import exact_option_models, smdp_value_iteration
from ldlf.rl.options.option import primitive_options
from ldlf.rl.options.subgoal import subgoal_policy_values


@pytest.fixture(scope="module")
def env() -> FourRoomsEnv:
    return FourRoomsEnv(gamma=0.9)


def test_state_graph_is_the_grid(env: FourRoomsEnv) -> None:
    graph = state_graph(env.mdp)
    assert graph.number_of_nodes() == 104
    # 4-neighbour adjacency of the free cells
    table = env.layout.neighbour_table()
    expected = {(min(s, int(t)), max(s, int(t))) for s in range(104) for t in table[s] if t != s}
    assert {(min(u, v), max(u, v)) for u, v in graph.edges} == expected


def test_partitioning_finds_the_four_hallways(env: FourRoomsEnv) -> None:
    graph = state_graph(env.mdp)
    bottlenecks, blocks = partition_bottlenecks(graph, 4)
    assert sorted(bottlenecks) == sorted(env.layout.hallways())
    assert sorted(len(b) for b in blocks) == [20, 26, 27, 31]  # rooms of 20-30 cells + hallways
    assert sorted(s for b in blocks for s in b) == list(range(104))


def test_betweenness_peaks_next_to_every_hallway(env: FourRoomsEnv) -> None:
    layout = env.layout
    found = betweenness_bottlenecks(state_graph(env.mdp), 4)
    halls = [layout.cells[h] for h in layout.hallways()]
    nearest = []
    for s in found:
        x, y = layout.cells[s]
        distances = [abs(x - hx) + abs(y - hy) for hx, hy in halls]
        nearest.append((min(distances), int(np.argmin(distances))))
    # one peak per hallway, each on a cell at the hallway's mouth (one step away)
    assert sorted(i for _, i in nearest) == [0, 1, 2, 3]
    assert all(d == 1 for d, _ in nearest)


def test_bottleneck_options_are_hallway_options_with_optimal_policies(env: FourRoomsEnv) -> None:
    mdp, layout = env.mdp, env.layout
    found = bottleneck_options(mdp, layout.hallways())
    hand = hallway_options(layout)
    assert len(found) == len(hand) == 8
    n = layout.num_states
    for o, h in zip(found, hand, strict=True):
        np.testing.assert_array_equal(o.initiation_vector(n), h.initiation_vector(n))
        np.testing.assert_array_equal(o.termination_vector(n), h.termination_vector(n))
        beta = o.termination_vector(n)
        target = int(o.name.split("->")[1])
        g = np.zeros(n)
        g[target] = 1.0
        mine = subgoal_policy_values(mdp, o.policy_matrix(n), beta, g)
        theirs = subgoal_policy_values(mdp, h.policy_matrix(n), beta, g)
        where = o.initiation_vector(n)
        # the discovered policy maximises the discounted chance of stopping at its hallway
        assert np.all(mine[where] >= theirs[where] - 1e-12)
        assert mine[where].min() > 0.1


def test_discovered_options_plan_the_same_optimum_faster_than_primitives() -> None:
    env = FourRoomsEnv(goal=(9, 7), gamma=0.9)
    free = FourRoomsEnv(gamma=0.9)
    graph = state_graph(free.mdp)
    discovered = bottleneck_options(free.mdp, partition_bottlenecks(graph, 4)[0], graph=graph)
    primitives = primitive_options(4)
    runs = {}
    for name, options in (("A", primitives), ("A+P", primitives + discovered)):
        result = smdp_value_iteration(exact_option_models(env.mdp, options), tolerance=1e-10)
        runs[name] = result
    np.testing.assert_allclose(runs["A"].values, runs["A+P"].values, atol=1e-8)
    assert runs["A+P"].sweeps < runs["A"].sweeps


def test_bad_arguments_are_named(env: FourRoomsEnv) -> None:
    graph = state_graph(env.mdp)
    with pytest.raises(ConfigError, match="positive count"):
        betweenness_bottlenecks(graph, 0)
    with pytest.raises(ConfigError, match="parts"):
        graph_partition(graph, 0)
    with pytest.raises(ConfigError, match="bottleneck states of the graph"):
        bottleneck_options(env.mdp, [500])
    with pytest.raises(ConfigError, match="border a region"):
        bottleneck_options(env.mdp, [])
    assert betweenness_bottlenecks(nx.path_graph(5), 1) == [2]
