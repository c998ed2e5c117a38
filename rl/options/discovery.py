"""Option discovery from bottleneck states (seed 000: "the most successful methods").

The state graph of a finite MDP links ``s`` and ``s'`` when some action moves from one to
the other.  Two ways of finding bottlenecks on it:

* **betweenness** (Şimşek & Barto 2004's reading of "states that many shortest paths go
  through"): the states whose betweenness centrality is a strict local maximum among their
  neighbours, highest first (:func:`betweenness_bottlenecks`);
* **graph partitioning** (the family of Menache et al. 2004 and Şimşek et al. 2005: cut
  the graph where few edges join dense blocks): greedy modularity maximisation into ``k``
  blocks; each pair of adjacent blocks contributes the state on its cut whose neighbours
  are split most evenly between the two (:func:`partition_bottlenecks`).

:func:`bottleneck_options` turns bottlenecks into subgoal options as Sutton, Precup &
Singh (1999) built hallway options: removing the bottlenecks splits the graph into
regions; each region gets one option per adjacent bottleneck, available in the region and
at its other bottlenecks, running inside the region (``beta = 0`` there, 1 elsewhere), with
the policy that maximises the discounted probability of stopping at its own bottleneck
(exact subgoal values, :func:`~ldlf.rl.options.subgoal.exact_subgoal_values`, subgoal value
1 at the bottleneck and 0 at the others).
"""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.options.option import Option
from ldlf.rl.options.subgoal import exact_subgoal_values
from ldlf.rl.tabular.mdp import TabularMDP, greedy_policy

__all__ = [
    "betweenness_bottlenecks",
    "bottleneck_options",
    "graph_partition",
    "partition_bottlenecks",
    "state_graph",
]


def state_graph(mdp: TabularMDP) -> nx.Graph:
    """Undirected graph of the states, an edge where some action moves between two states."""
    moves = (mdp.transitions > 0).any(axis=1)
    graph = nx.Graph()
    graph.add_nodes_from(range(mdp.num_states))
    s, t = np.nonzero(moves | moves.T)
    graph.add_edges_from((int(a), int(b)) for a, b in zip(s, t, strict=True) if a < b)
    return graph


def betweenness_bottlenecks(graph: nx.Graph, count: int, *, radius: int = 2) -> list[int]:
    """The ``count`` states of highest betweenness among the local maxima.

    A state is a local maximum when its betweenness exceeds that of every other state
    within ``radius`` edges (ties go to the lower state number).

    Example:
        >>> betweenness_bottlenecks(nx.barbell_graph(4, 1), 1)
        [4]
    """
    if count < 1:
        raise ConfigError(f"expected a positive count, actually: {count}")
    centrality = nx.betweenness_centrality(graph)
    if radius < 1:
        raise ConfigError(f"expected a radius >= 1, actually: {radius}")

    def rank(s: int) -> tuple[float, int]:
        return (centrality[s], -s)

    peaks = [
        s
        for s in graph.nodes
        if centrality[s] > 0
        and all(
            rank(s) > rank(t)
            for t in nx.single_source_shortest_path_length(graph, s, cutoff=radius)
            if t != s
        )
    ]
    return sorted(peaks, key=lambda s: (-centrality[s], s))[:count]


def graph_partition(graph: nx.Graph, parts: int) -> list[list[int]]:
    """Blocks of densely linked states: greedy modularity maximisation into ``parts`` blocks.

    Clauset, Newman & Moore's agglomeration (networkx), stopped at exactly ``parts``
    communities; deterministic.
    """
    if not 1 <= parts <= graph.number_of_nodes():
        raise ConfigError(f"expected 1 <= parts <= {graph.number_of_nodes()}, actually: {parts}")
    blocks = nx.community.greedy_modularity_communities(graph, cutoff=parts, best_n=parts)
    return sorted((sorted(int(s) for s in b) for b in blocks), key=lambda b: b[0])


def partition_bottlenecks(graph: nx.Graph, parts: int) -> tuple[list[int], list[list[int]]]:
    """Bottlenecks on the cuts of :func:`graph_partition`, and the blocks.

    Returns:
        ``(bottlenecks, blocks)``: one state per pair of adjacent blocks, sorted: among the
        endpoints of the pair's cut edges, the one whose neighbours are split most evenly
        between the two blocks (the narrowest point between them; ties to the higher
        betweenness, then the lower state).
    """
    blocks = graph_partition(graph, parts)
    block_of = {s: i for i, block in enumerate(blocks) for s in block}
    centrality = nx.betweenness_centrality(graph)
    best: dict[tuple[int, int], int] = {}

    def key(s: int, pair: tuple[int, int]) -> tuple[float, float, int]:
        sides = [block_of[t] for t in graph.neighbors(s)]
        balance = min(sides.count(pair[0]), sides.count(pair[1])) / max(len(sides), 1)
        return (balance, centrality[s], -s)

    for u, v in graph.edges:
        i, j = block_of[u], block_of[v]
        if i == j:
            continue
        pair = (min(i, j), max(i, j))
        for s in (u, v):
            if pair not in best or key(s, pair) > key(best[pair], pair):
                best[pair] = s
    return sorted(set(best.values())), blocks


def bottleneck_options(
    mdp: TabularMDP, bottlenecks: Sequence[int], *, graph: nx.Graph | None = None
) -> list[Option]:
    """Subgoal options between the regions that the bottlenecks separate.

    Args:
        mdp: The MDP (its dynamics and discount shape the option policies).
        bottlenecks: The subgoal states.
        graph: The state graph (:func:`state_graph` of ``mdp`` by default).

    Returns:
        Options ordered by region, then bottleneck, named ``"region<i>-><state>"``.

    Raises:
        ConfigError: If no bottleneck borders a region (nothing to build).
    """
    g = state_graph(mdp) if graph is None else graph
    subgoals = sorted({int(b) for b in bottlenecks})
    for b in subgoals:
        if b not in g:
            raise ConfigError(f"expected bottleneck states of the graph, actually: {b}")
    rest = g.subgraph([s for s in g.nodes if s not in set(subgoals)])
    regions = sorted((sorted(c) for c in nx.connected_components(rest)), key=lambda c: c[0])
    n = mdp.num_states
    options: list[Option] = []
    for i, region in enumerate(regions):
        inside = set(region)
        doors = sorted({b for b in subgoals if any(t in inside for t in g.neighbors(b))})
        for target in doors:
            beta = np.ones(n)
            beta[region] = 0.0
            value = np.zeros(n)
            value[target] = 1.0
            q = exact_subgoal_values(mdp, beta, value)
            initiation = np.zeros(n, dtype=bool)
            initiation[region] = True
            initiation[[d for d in doors if d != target]] = True
            options.append(Option(initiation, greedy_policy(q), beta, name=f"region{i}->{target}"))
    if not options:
        raise ConfigError("expected bottlenecks that border a region, actually: none do")
    return options
