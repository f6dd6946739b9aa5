"""A* on the course's cost map, with Dijkstra and BFS as its special cases.

The grid is a graph: a node per free cell (known and not occupied on the *inflated* map), an edge to each
of the 4 or 8 neighbours. As in the course, the cost of stepping from cell u to its neighbour v is the
step length in cells (1, or sqrt 2 on a diagonal) plus the cost-map value of v, so paths keep away from
walls. A* orders the search by ``f = g + h`` with an admissible heuristic ``h`` (Manhattan for
4-connectivity, Euclidean - or the tighter octile distance - for 8-connectivity); ``h = 0`` is Dijkstra,
and ``h = 0`` with unit step costs is breadth-first search.

How it is fast in Python. A* with a consistent heuristic is exactly Dijkstra's algorithm on the reduced
edge costs ``w'(u, v) = w(u, v) - h(u) + h(v) >= 0`` (every path from s to t changes by the same
``h(t) - h(s)``, so the optimal path is the same and nodes are settled in order of f). The graph is built
once per map as a compressed sparse matrix; a plan reweights the edges with numpy and runs scipy's
compiled Dijkstra with a distance ``limit``, which settles only nodes with ``f <= h(s) + limit`` - the
nodes A* would expand. The limit starts at 8 + 0.3 h(start) and doubles until the goal is
settled, so each attempt is a bounded A* and the last one is exact. Unreachable goals are rejected before
any search by comparing the connected components of start and goal (computed once per map).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_array
from scipy.sparse.csgraph import connected_components, dijkstra

from servicebot.skills.costmap import free_mask
from servicebot.skills.gridmap import GridMap

SQRT2 = math.sqrt(2.0)
OFFSETS_4 = ((-1, 0), (1, 0), (0, -1), (0, 1))
OFFSETS_8 = OFFSETS_4 + ((-1, -1), (-1, 1), (1, -1), (1, 1))
HEURISTICS = ("manhattan", "euclidean", "octile", "zero")
# First search budget (reduced cost over h(start)) and its growth when the goal is not yet settled.
BUDGET_BASE, BUDGET_FRACTION, BUDGET_GROWTH = 8.0, 0.3, 2.0


@dataclass
class PlanResult:
    """What every planner returns: a path or a failure with the reason, never an exception."""

    success: bool
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (N, 2) world x, y
    cells: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=int))  # (N, 2) row, col
    cost: float = math.inf  # in the planner's cost units (A*: cells + cost map)
    reason: str = ""  # why it failed; empty on success
    expanded: int = 0  # nodes settled (A*) or tree nodes (RRT)
    planner: str = ""

    @property
    def length_m(self) -> float:
        if len(self.path) < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())

    @staticmethod
    def failure(reason: str, planner: str, expanded: int = 0) -> "PlanResult":
        return PlanResult(False, reason=reason, planner=planner, expanded=expanded)


def heuristic_values(kind: str, dr: np.ndarray, dc: np.ndarray) -> np.ndarray:
    """Heuristic in cells for row/column offsets to the goal."""
    dr, dc = np.abs(dr), np.abs(dc)
    if kind == "manhattan":
        return dr + dc
    if kind == "euclidean":
        return np.hypot(dr, dc)
    if kind == "octile":
        return np.maximum(dr, dc) + (SQRT2 - 1.0) * np.minimum(dr, dc)
    if kind == "zero":
        return np.zeros(np.broadcast(dr, dc).shape)
    raise ValueError(f"heuristic must be one of {', '.join(HEURISTICS)}, got {kind!r}")


class AStarPlanner:
    """A* over the free cells of an inflated grid, with the course's cost-map term.

    ``grid`` is the inflated map (cells > 50 or < 0 are blocked); ``cost`` the cost map (same shape,
    cell units, e.g. :func:`servicebot.skills.costmap.cost_map`), weighted by ``cost_weight``.
    ``heuristic`` defaults to Manhattan for 4-connectivity and Euclidean for 8; Manhattan with 8
    neighbours would overestimate and is refused. ``unit_costs=True`` makes every step cost 1 (BFS).
    """

    def __init__(self, grid: GridMap, cost: np.ndarray | None = None, connectivity: int = 8,
                 heuristic: str | None = None, cost_weight: float = 1.0, unit_costs: bool = False):
        if connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {connectivity}")
        heuristic = heuristic or ("manhattan" if connectivity == 4 else "euclidean")
        if heuristic not in HEURISTICS:
            raise ValueError(f"heuristic must be one of {', '.join(HEURISTICS)}, got {heuristic!r}")
        # Admissible pairs: with 8 neighbours a diagonal step costs sqrt 2 (1 with unit costs), so
        # Manhattan overestimates there, and with unit diagonal steps only h = 0 stays below the truth.
        overestimates = connectivity == 8 and (heuristic == "manhattan" or unit_costs and heuristic != "zero")
        if overestimates:
            raise ValueError(f"heuristic {heuristic!r} overestimates with {connectivity}-connectivity"
                             f"{' and unit costs' if unit_costs else ''}; use "
                             f"{'zero' if unit_costs else 'euclidean, octile or zero'}")
        self.grid, self.connectivity, self.heuristic = grid, connectivity, heuristic
        self.unit_costs = unit_costs
        self.name = ("bfs" if unit_costs and heuristic == "zero" else
                     "dijkstra" if heuristic == "zero" else f"astar-{connectivity}-{heuristic}")
        rows, cols = grid.shape
        self.free = free_mask(grid)
        self.cost = np.zeros(grid.shape) if cost is None or unit_costs else np.asarray(cost, dtype=float) * cost_weight
        if self.cost.shape != grid.shape:
            raise ValueError(f"cost map shape {self.cost.shape} differs from the grid's {grid.shape}")
        # Node numbering: free cells in raster order; node_of[cell] = -1 for blocked cells.
        self.node_of = np.full(grid.shape, -1, dtype=np.int32)
        self.node_of[self.free] = np.arange(int(self.free.sum()), dtype=np.int32)
        self.node_rc = np.argwhere(self.free).astype(float)
        sources, targets, weights = [], [], []
        for dr, dc in (OFFSETS_4 if connectivity == 4 else OFFSETS_8):
            # Cells (r, c) and their neighbours (r + dr, c + dc), both inside the grid, as aligned slices.
            src = (slice(max(0, -dr), rows - max(0, dr)), slice(max(0, -dc), cols - max(0, dc)))
            dst = (slice(max(0, dr), rows - max(0, -dr)), slice(max(0, dc), cols - max(0, -dc)))
            both = self.free[src] & self.free[dst]
            step = 1.0 if unit_costs else math.hypot(dr, dc)
            sources.append(self.node_of[src][both])
            targets.append(self.node_of[dst][both])
            weights.append(step + self.cost[dst][both])
        n = len(self.node_rc)
        graph = csr_array((np.concatenate(weights), (np.concatenate(sources), np.concatenate(targets))),
                          shape=(n, n))
        graph.sum_duplicates()
        graph.indices = graph.indices.astype(np.int32)
        graph.indptr = graph.indptr.astype(np.int32)
        self.graph = graph
        self._edge_source = np.repeat(np.arange(n, dtype=np.int32), np.diff(graph.indptr))
        self._reduced = csr_array((graph.data.copy(), graph.indices, graph.indptr), shape=(n, n))
        _, self.component = connected_components(graph, directed=False)

    # --- public API -------------------------------------------------------------------------------
    def plan(self, start_xy, goal_xy) -> PlanResult:
        """Plan between world points (x, y); the path runs through cell centres from start to goal cell."""
        start_rc = self.grid.world_to_cell(np.asarray(start_xy, dtype=float)[:2])
        goal_rc = self.grid.world_to_cell(np.asarray(goal_xy, dtype=float)[:2])
        return self.plan_cells(tuple(start_rc), tuple(goal_rc), labels=(tuple(start_xy[:2]), tuple(goal_xy[:2])))

    def plan_cells(self, start_rc, goal_rc, labels=None) -> PlanResult:
        start_rc, goal_rc = (int(start_rc[0]), int(start_rc[1])), (int(goal_rc[0]), int(goal_rc[1]))
        labels = labels or (start_rc, goal_rc)
        for what, rc, label in (("start", start_rc, labels[0]), ("goal", goal_rc, labels[1])):
            if not self.grid.in_bounds(np.array(rc)):
                return PlanResult.failure(f"{what} {label} is outside the map", self.name)
            if self.node_of[rc] < 0:
                return PlanResult.failure(f"{what} {label} is blocked (occupied, unknown or within the "
                                          "inflation radius of an obstacle)", self.name)
        s, t = int(self.node_of[start_rc]), int(self.node_of[goal_rc])
        if self.component[s] != self.component[t]:
            return PlanResult.failure(f"no path: goal {labels[1]} cannot be reached from start {labels[0]}",
                                      self.name)
        if s == t:
            return self._result([s], 0)
        h = heuristic_values(self.heuristic, self.node_rc[:, 0] - goal_rc[0], self.node_rc[:, 1] - goal_rc[1])
        if self.heuristic == "zero":
            graph = self.graph
        else:
            graph = self._reduced
            # w' = w - h(u) + h(v); consistency makes it >= 0 up to rounding, which the clip removes.
            np.add(self.graph.data, h[graph.indices], out=graph.data)
            graph.data -= h[self._edge_source]
            np.maximum(graph.data, 0.0, out=graph.data)
        # Bounded searches with a growing budget on the reduced cost (the 'detour' over h(start)).
        budget = BUDGET_BASE + BUDGET_FRACTION * float(h[s]) if self.heuristic != "zero" else 8.0 + 1.5 * float(
            heuristic_values("euclidean", *(np.array(start_rc) - goal_rc)))
        while True:
            distance, predecessor = dijkstra(graph, indices=s, limit=budget, return_predecessors=True)
            if np.isfinite(distance[t]):
                break
            budget *= BUDGET_GROWTH
        expanded = int(np.count_nonzero(np.isfinite(distance)))
        nodes = [t]
        while nodes[-1] != s:
            nodes.append(int(predecessor[nodes[-1]]))
        return self._result(nodes[::-1], expanded)

    def path_cost(self, cells: np.ndarray) -> float:
        """Cost of a cell path under this planner's step costs (for checking and comparing)."""
        cells = np.asarray(cells)
        if len(cells) < 2:
            return 0.0
        steps = np.abs(np.diff(cells, axis=0))
        lengths = np.ones(len(steps)) if self.unit_costs else np.where(steps.sum(axis=1) == 2, SQRT2, 1.0)
        return float(lengths.sum() + self.cost[cells[1:, 0], cells[1:, 1]].sum())

    # --- internals --------------------------------------------------------------------------------
    def _result(self, nodes: list[int], expanded: int) -> PlanResult:
        cells = self.node_rc[nodes].astype(int)
        return PlanResult(True, self.grid.cell_to_world(cells), cells, self.path_cost(cells), "", expanded, self.name)


def dijkstra_planner(grid: GridMap, cost: np.ndarray | None = None, connectivity: int = 8,
                     cost_weight: float = 1.0) -> AStarPlanner:
    """A* with h = 0."""
    return AStarPlanner(grid, cost, connectivity, "zero", cost_weight)


def bfs_planner(grid: GridMap, connectivity: int = 4) -> AStarPlanner:
    """A* with h = 0 and unit step costs: breadth-first search (fewest steps)."""
    return AStarPlanner(grid, None, connectivity, "zero", unit_costs=True)
