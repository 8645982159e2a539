"""Shortest paths on a weighted undirected graph with ``scipy.sparse.csgraph.dijkstra``."""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra


def shortest_path(n_nodes: int, edges, weights, source: int, target: int) -> tuple[list[int], float]:
    """Node sequence source .. target and its total weight, or ([], inf) when unreachable.

    edges: (E, 2) node indices (each undirected edge once); weights: (E,) > 0.
    """
    edges = np.asarray(edges, np.int64).reshape(-1, 2)
    w = np.asarray(weights, float).reshape(-1)
    if len(w) != len(edges):
        raise ValueError(f"{len(edges)} edges but {len(w)} weights")
    if (w <= 0).any() or not np.isfinite(w).all():
        raise ValueError("edge weights must be finite and positive")
    if source == target:
        return [int(source)], 0.0
    graph = sp.csr_matrix((w, (edges[:, 0], edges[:, 1])), shape=(n_nodes, n_nodes))
    dist, pred = dijkstra(graph, directed=False, indices=int(source), return_predecessors=True)
    if not np.isfinite(dist[target]):
        return [], float("inf")
    path = [int(target)]
    while path[-1] != source:
        path.append(int(pred[path[-1]]))
    return path[::-1], float(dist[target])


class TargetSearch:
    """Cheapest routes from every node to one target on a fixed undirected graph whose weights
    change: the graph is stored once in symmetric CSR form and each call only fills in weights.

    n_nodes; edges (E, 2) node indices (each undirected edge once).
    """

    def __init__(self, n_nodes: int, edges):
        edges = np.asarray(edges, np.int64).reshape(-1, 2)
        self.n_nodes = int(n_nodes)
        n_edges = len(edges)
        rows = np.concatenate([edges[:, 0], edges[:, 1]])
        cols = np.concatenate([edges[:, 1], edges[:, 0]])
        order = np.lexsort((cols, rows))
        self._slot_edge = np.concatenate([np.arange(n_edges), np.arange(n_edges)])[order]
        self._indices = cols[order].astype(np.int32)
        self._indptr = np.zeros(self.n_nodes + 1, np.int32)
        np.cumsum(np.bincount(rows, minlength=self.n_nodes), out=self._indptr[1:])
        # one matrix whose weights each call overwrites in place (no construction per call)
        self._graph = sp.csr_matrix((np.ones(len(self._indices)), self._indices, self._indptr),
                                    shape=(self.n_nodes,) * 2)

    def to_target(self, weights, target: int) -> tuple[np.ndarray, np.ndarray]:
        """(cost (N,), next (N,)): the cheapest route's total weight from each node to ``target``
        (inf when there is none) and the node after it on that route (negative at the target and
        where there is none). weights: (E,) > 0, in the order of ``edges``."""
        w = np.asarray(weights, float).reshape(-1)
        if not np.all((w > 0) & (w < np.inf)):
            raise ValueError("edge weights must be finite and positive")
        np.take(w, self._slot_edge, out=self._graph.data)
        return dijkstra(self._graph, directed=True, indices=int(target), return_predecessors=True)
