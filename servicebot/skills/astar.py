"""A* on the course's cost map, with Dijkstra and BFS as its special cases.

The grid is a graph: a node per free cell (known and not occupied on the *inflated* map), an edge to each
of the 4 or 8 neighbours. As in the course, the cost of stepping from cell u to its neighbour v is the
step length in cells (1, or sqrt 2 on a diagonal) plus the cost-map value of v, so paths keep away from
walls. A* orders the search by ``f = g + h`` with an admissible heuristic ``h`` (Manhattan for
4-connectivity, Euclidean - or the tighter octile distance - for 8-connectivity); ``h = 0`` is Dijkstra,
and ``h = 0`` with unit step costs is breadth-first search.

The search is the textbook one: an open list as a binary heap of ``(f, cell)``, the best known ``g`` per
cell, a closed set, and a stop as soon as the goal leaves the heap (with a consistent heuristic its ``g``
is then optimal). Stale heap entries - a cell pushed again with a lower ``g`` - are skipped when popped
(lazy deletion), which is simpler and faster than a decrease-key. The loop runs over the flat grid
(cell = row * cols + col) with a ring of blocked cells around it, so a neighbour is ``cell + offset``
with no bounds test, and it is compiled by numba (``@njit(cache=True)``: compiled on first use, then
loaded from ``__pycache__``), which makes it C-fast while staying the plain algorithm. The planner keeps
the search arrays between plans, since allocating them afresh costs more than a short search.
Unreachable goals are rejected before any search by comparing the connected regions of start and goal
(labelled once per map), so a failure does not have to exhaust the start's whole region.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from scipy import ndimage

from servicebot.skills.costmap import free_mask
from servicebot.skills.gridmap import GridMap

SQRT2 = math.sqrt(2.0)
OFFSETS_4 = ((-1, 0), (1, 0), (0, -1), (0, 1))
OFFSETS_8 = OFFSETS_4 + ((-1, -1), (-1, 1), (1, -1), (1, 1))
HEURISTICS = ("manhattan", "euclidean", "octile", "zero")
HEURISTIC_CODE = {name: code for code, name in enumerate(HEURISTICS)}  # the kernel's integer names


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
    """Heuristic in cells for row/column offsets to the goal (vectorized; the kernel has its own copy)."""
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


@numba.njit(cache=True)
def _heuristic(code: int, r: int, c: int, goal_r: int, goal_c: int) -> float:
    """The heuristic for cell (r, c); ``code`` indexes HEURISTICS."""
    dr, dc = abs(r - goal_r), abs(c - goal_c)
    if code == 0:  # manhattan
        return float(dr + dc)
    if code == 1:  # euclidean
        return math.sqrt(dr * dr + dc * dc)
    if code == 2:  # octile
        return max(dr, dc) + (math.sqrt(2.0) - 1.0) * min(dr, dc)
    return 0.0


@numba.njit(cache=True)
def _sift_up(keys: np.ndarray, items: np.ndarray, i: int, key: float, item: int) -> None:
    """Put (key, item) at hole ``i``, moving parents with a larger key down until the key fits."""
    while i > 0:
        parent = (i - 1) // 2
        if keys[parent] <= key:
            break
        keys[i], items[i] = keys[parent], items[parent]
        i = parent
    keys[i], items[i] = key, item


@numba.njit(cache=True)
def _heap_push(keys: np.ndarray, items: np.ndarray, size: int, key: float, item: int) -> int:
    """Add (key, item) to the binary min-heap in keys[:size], items[:size]; returns the new size."""
    _sift_up(keys, items, size, key, item)
    return size + 1


@numba.njit(cache=True)
def _heap_pop(keys: np.ndarray, items: np.ndarray, size: int) -> int:
    """Remove the root (smallest key) of the heap of ``size`` entries; returns its item (size - 1 remain).

    Bottom-up variant: the hole left by the root moves down to a leaf along the smaller children (no
    comparison with the moving key, so no hard-to-predict branch per level), then the last entry fills
    it and sifts up - usually not at all, since it was a leaf already.
    """
    top = items[0]
    size -= 1
    key, item = keys[size], items[size]
    i, child = 0, 1
    while child + 1 < size:
        child += keys[child + 1] < keys[child]  # the smaller of the two children
        keys[i], items[i] = keys[child], items[child]
        i, child = child, 2 * child + 1
    if child < size:  # a last, single child
        keys[i], items[i] = keys[child], items[child]
        i = child
    _sift_up(keys, items, i, key, item)
    return top


def heap_capacity(cells: int, moves: int) -> int:
    """Open-list entries A* can need: every push follows an improvement of g along an edge, and each
    edge is relaxed once (when its source cell is closed), so pushes <= 1 + edges <= 1 + moves * cells."""
    return 1 + moves * cells


@numba.njit(cache=True)
def astar_search(blocked: np.ndarray, enter_cost: np.ndarray, cols: int, start: int, goal: int,
                 move_dr: np.ndarray, move_dc: np.ndarray, move_length: np.ndarray, heuristic: int,
                 g: np.ndarray, parent: np.ndarray, closed: np.ndarray, heap_f: np.ndarray, heap_cell: np.ndarray):
    """A* on a flat grid. Returns (cost, path of flat cells from start to goal, expanded count).

    ``blocked`` (bool) and ``enter_cost`` (the cost-map term of entering each cell) are flat arrays of
    a grid with ``cols`` columns whose outer ring is blocked, so a neighbour never leaves the
    array; the moves are the neighbour offsets (rows, columns) and their step lengths. ``heuristic``
    indexes HEURISTICS. An unreachable goal gives cost inf and an empty path.

    The rest is scratch storage the caller keeps between searches (fresh arrays of this size would
    cost more page faults than the search itself): ``g`` (float64), ``parent`` (int32) and ``closed``
    (bool), one entry per cell, and the open list ``heap_f`` (float64) / ``heap_cell`` (int32), at
    least :func:`heap_capacity` long. Cells are int32 (grids up to 2**31 cells), which halves the
    memory the search walks through.
    """
    goal_r, goal_c = goal // cols, goal % cols
    for cell in range(g.size):  # (an explicit loop: numba's slice assignment of bools is slow)
        g[cell] = np.inf
        closed[cell] = blocked[cell]  # blocked cells count as closed: one test rejects both
    # parent needs no reset: it is read only along the path, whose cells this search has reached.
    move_flat = (move_dr * cols + move_dc).astype(np.int32)
    # The open list: a binary heap of (f, cell) in heap_f / heap_cell.
    g[start] = 0.0
    size = _heap_push(heap_f, heap_cell, 0, _heuristic(heuristic, start // cols, start % cols, goal_r, goal_c),
                      start)
    expanded = 0
    while size > 0:
        cell = _heap_pop(heap_f, heap_cell, size)
        size -= 1
        if cell == goal:
            break
        if closed[cell]:
            continue  # a stale entry: this cell was already settled with a lower g
        closed[cell] = True
        expanded += 1
        r, c, g_cell = cell // cols, cell % cols, g[cell]
        for k in range(move_flat.size):
            neighbour = cell + move_flat[k]
            if closed[neighbour]:
                continue
            new_g = g_cell + move_length[k] + enter_cost[neighbour]
            if new_g < g[neighbour]:
                g[neighbour] = new_g
                parent[neighbour] = cell
                f = new_g + _heuristic(heuristic, r + move_dr[k], c + move_dc[k], goal_r, goal_c)
                size = _heap_push(heap_f, heap_cell, size, f, neighbour)
    if g[goal] == np.inf:  # the heap ran dry before the goal was reached
        return np.inf, np.zeros(0, dtype=np.int64), expanded
    # Walk the parents back from the goal.
    length = 1
    cell = goal
    while cell != start:
        cell = parent[cell]
        length += 1
    path = np.empty(length, dtype=np.int64)
    cell = goal
    for i in range(length - 1, -1, -1):
        path[i] = cell
        cell = parent[cell]
    return g[goal], path, expanded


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
        self.free = free_mask(grid)
        self.cost = np.zeros(grid.shape) if cost is None or unit_costs else np.asarray(cost, dtype=float) * cost_weight
        if self.cost.shape != grid.shape:
            raise ValueError(f"cost map shape {self.cost.shape} differs from the grid's {grid.shape}")
        offsets = np.array(OFFSETS_4 if connectivity == 4 else OFFSETS_8, dtype=np.int64)
        self._move_dr, self._move_dc = offsets[:, 0].copy(), offsets[:, 1].copy()
        self._move_length = np.ones(len(offsets)) if unit_costs else np.hypot(offsets[:, 0], offsets[:, 1])
        # The kernel's grid: one blocked cell of padding all round, flattened (cell = row * cols + col).
        self._padded_cols = grid.shape[1] + 2
        self._blocked = ~np.pad(self.free, 1, constant_values=False).ravel()
        self._enter_cost = np.pad(self.cost, 1).ravel()
        # Search storage, reused by every plan (so one planner is not for several threads at once);
        # np.empty only reserves the open list - pages a search never reaches are never touched.
        capacity = heap_capacity(self._blocked.size, len(offsets))
        self._heap_f, self._heap_cell = np.empty(capacity), np.empty(capacity, dtype=np.int32)
        cells = self._blocked.size
        self._g, self._parent, self._closed = np.empty(cells), np.empty(cells, np.int32), np.empty(cells, bool)
        # Connected regions of free cells under this connectivity (a diagonal step needs only its target
        # free, so 8-connectivity is the full 3 x 3 neighbourhood).
        structure = ndimage.generate_binary_structure(2, 1 if connectivity == 4 else 2)
        self.region, _ = ndimage.label(self.free, structure)
        # Compile (or load from the numba cache) now, so the first real plan is not the slow one.
        self._search((0, 0), (0, 0))

    # --- public API -------------------------------------------------------------------------------
    def plan(self, start_xy, goal_xy) -> PlanResult:
        """Plan between world points (x, y); the path runs through cell centres from start to goal cell."""
        start_rc, goal_rc = self.grid.world_to_cell(np.array([start_xy[:2], goal_xy[:2]], dtype=float)).tolist()
        labels = tuple(f"({float(p[0]):.2f}, {float(p[1]):.2f})" for p in (start_xy, goal_xy))
        return self.plan_cells(start_rc, goal_rc, labels=labels)

    def plan_cells(self, start_rc, goal_rc, labels=None) -> PlanResult:
        start_rc, goal_rc = (int(start_rc[0]), int(start_rc[1])), (int(goal_rc[0]), int(goal_rc[1]))
        labels = labels or (start_rc, goal_rc)
        rows, cols = self.grid.shape
        for what, rc, label in (("start", start_rc, labels[0]), ("goal", goal_rc, labels[1])):
            if not (0 <= rc[0] < rows and 0 <= rc[1] < cols):
                return PlanResult.failure(f"{what} {label} is outside the map", self.name)
            if not self.free[rc]:
                return PlanResult.failure(f"{what} {label} is blocked (occupied, unknown or within the "
                                          "inflation radius of an obstacle)", self.name)
        if self.region[start_rc] != self.region[goal_rc]:
            return PlanResult.failure(f"no path: goal {labels[1]} cannot be reached from start {labels[0]}",
                                      self.name)
        cost, flat_path, expanded = self._search(start_rc, goal_rc)
        if not math.isfinite(cost):  # cannot happen within one region; kept so a failure is never silent
            return PlanResult.failure(f"no path: goal {labels[1]} cannot be reached from start {labels[0]}",
                                      self.name, expanded)
        cells = np.empty((len(flat_path), 2), dtype=int)
        cells[:, 0], cells[:, 1] = np.divmod(flat_path, self._padded_cols)
        cells -= 1  # the padding ring
        return PlanResult(True, self.grid.cell_to_world(cells), cells, float(cost), "", expanded, self.name)

    def path_cost(self, cells: np.ndarray) -> float:
        """Cost of a cell path under this planner's step costs (for checking and comparing)."""
        cells = np.asarray(cells)
        if len(cells) < 2:
            return 0.0
        steps = np.abs(np.diff(cells, axis=0))
        lengths = np.ones(len(steps)) if self.unit_costs else np.where(steps.sum(axis=1) == 2, SQRT2, 1.0)
        return float(lengths.sum() + self.cost[cells[1:, 0], cells[1:, 1]].sum())

    # --- internals --------------------------------------------------------------------------------
    def _search(self, start_rc: tuple[int, int], goal_rc: tuple[int, int]):
        """Run the kernel between two grid cells (row, col) on the padded flat grid."""
        cols = self._padded_cols
        start, goal = (start_rc[0] + 1) * cols + start_rc[1] + 1, (goal_rc[0] + 1) * cols + goal_rc[1] + 1
        return astar_search(self._blocked, self._enter_cost, cols, start, goal,
                            self._move_dr, self._move_dc, self._move_length, HEURISTIC_CODE[self.heuristic],
                            self._g, self._parent, self._closed, self._heap_f, self._heap_cell)


def dijkstra_planner(grid: GridMap, cost: np.ndarray | None = None, connectivity: int = 8,
                     cost_weight: float = 1.0) -> AStarPlanner:
    """A* with h = 0."""
    return AStarPlanner(grid, cost, connectivity, "zero", cost_weight)


def bfs_planner(grid: GridMap, connectivity: int = 4) -> AStarPlanner:
    """A* with h = 0 and unit step costs: breadth-first search (fewest steps)."""
    return AStarPlanner(grid, None, connectivity, "zero", unit_costs=True)
