"""Rapidly-exploring random trees: RRT and bidirectional RRT (RRT-Connect) on the inflated grid.

RRT grows a tree from the start: sample a random free point (the goal itself with probability
``goal_bias``), find the nearest tree node, and step at most ``epsilon`` metres towards the sample; the
new node is kept if the segment stays on free cells of the inflated map. It stops when a node can see the
goal within ``epsilon``, or fails after ``max_iterations`` samples.

The bidirectional variant grows one tree from each end; after every extension of one tree the other
tries to *connect* to the new node by repeated epsilon steps. A connection joins the two paths. Both
return the same :class:`~servicebot.skills.astar.PlanResult` as A* (cost = path length in metres), so
either planner can drive the same follower. RRT paths are feasible, not optimal - smooth them.
"""
from __future__ import annotations

import math

import numpy as np

from servicebot.skills.astar import PlanResult
from servicebot.skills.costmap import free_mask
from servicebot.skills.gridmap import GridMap
from servicebot.skills.path_smoothing import segments_free


class _Tree:
    """Nodes in a growing array, with parent links; nearest neighbour by brute force in numpy."""

    def __init__(self, root: np.ndarray, capacity: int):
        self.nodes = np.zeros((capacity + 1, 2))
        self.parent = np.full(capacity + 1, -1, dtype=int)
        self.nodes[0] = root
        self.count = 1

    def nearest(self, point: np.ndarray) -> int:
        d = self.nodes[:self.count] - point
        return int(np.argmin(np.einsum("ij,ij->i", d, d)))

    def add(self, point: np.ndarray, parent: int) -> int:
        self.nodes[self.count] = point
        self.parent[self.count] = parent
        self.count += 1
        return self.count - 1

    def branch(self, index: int) -> np.ndarray:
        """Points from the root to node ``index``."""
        out = []
        while index >= 0:
            out.append(self.nodes[index])
            index = self.parent[index]
        return np.array(out[::-1])


class RRTPlanner:
    def __init__(self, grid: GridMap, epsilon: float = 0.5, max_iterations: int = 3000, goal_bias: float = 0.1,
                 bidirectional: bool = False, rng: np.random.Generator | int | None = None):
        self.grid, self.epsilon, self.max_iterations = grid, float(epsilon), int(max_iterations)
        self.goal_bias, self.bidirectional = goal_bias, bidirectional
        self.rng = np.random.default_rng(rng)
        self.free = free_mask(grid)
        self._free_cells = np.argwhere(self.free)
        self.name = "birrt" if bidirectional else "rrt"

    def _segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        return segments_free(np.array([a, b]), self.grid, free=self.free)

    def _sample(self, goal: np.ndarray) -> np.ndarray:
        if self.rng.random() < self.goal_bias:
            return goal
        cell = self._free_cells[self.rng.integers(len(self._free_cells))]
        return self.grid.cell_to_world(cell) + self.rng.uniform(-0.5, 0.5, 2) * self.grid.resolution

    def _steer(self, tree: _Tree, target: np.ndarray) -> int | None:
        """One epsilon step of ``tree`` towards ``target``; index of the new node or None if blocked."""
        near = tree.nearest(target)
        origin = tree.nodes[near]
        d = target - origin
        length = math.hypot(*d)
        new = target if length <= self.epsilon else origin + d * (self.epsilon / length)
        if length < 1e-9 or not self._segment_free(origin, new):
            return None
        return tree.add(new, near)

    def plan(self, start_xy, goal_xy) -> PlanResult:
        start, goal = np.asarray(start_xy, dtype=float)[:2], np.asarray(goal_xy, dtype=float)[:2]
        for what, point in (("start", start), ("goal", goal)):
            rc = self.grid.world_to_cell(point)
            if not self.grid.in_bounds(rc):
                return PlanResult.failure(f"{what} {tuple(point)} is outside the map", self.name)
            if not self.free[rc[0], rc[1]]:
                return PlanResult.failure(f"{what} {tuple(point)} is blocked on the inflated map", self.name)
        if self._segment_free(start, goal):
            return self._result(np.array([start, goal]), 1)
        return self._bidirectional(start, goal) if self.bidirectional else self._single(start, goal)

    def _single(self, start: np.ndarray, goal: np.ndarray) -> PlanResult:
        tree = _Tree(start, self.max_iterations)
        for _ in range(self.max_iterations):
            new = self._steer(tree, self._sample(goal))
            if new is None:
                continue
            point = tree.nodes[new]
            if math.hypot(*(goal - point)) <= self.epsilon and self._segment_free(point, goal):
                return self._result(np.vstack([tree.branch(new), goal]), tree.count)
        return PlanResult.failure(f"no path found in {self.max_iterations} samples (epsilon {self.epsilon} m); "
                                  "raise max_iterations or epsilon", self.name, tree.count)

    def _bidirectional(self, start: np.ndarray, goal: np.ndarray) -> PlanResult:
        trees = [_Tree(start, 2 * self.max_iterations), _Tree(goal, 2 * self.max_iterations)]
        for i in range(self.max_iterations):
            grow, other = trees[i % 2], trees[1 - i % 2]
            new = self._steer(grow, self._sample(other.nodes[0]))
            if new is None:
                continue
            target = grow.nodes[new]
            # Connect: step the other tree towards the new node until it arrives or is blocked.
            while True:
                reached = self._steer(other, target)
                if reached is None:
                    break
                if math.hypot(*(other.nodes[reached] - target)) < 1e-9:
                    a, b = (grow, other) if grow is trees[0] else (other, grow)
                    ia, ib = (new, reached) if grow is trees[0] else (reached, new)
                    path = np.vstack([a.branch(ia), b.branch(ib)[::-1][1:]])
                    return self._result(path, trees[0].count + trees[1].count)
        return PlanResult.failure(f"no path found in {self.max_iterations} samples (epsilon {self.epsilon} m); "
                                  "raise max_iterations or epsilon", self.name, trees[0].count + trees[1].count)

    def _result(self, path: np.ndarray, expanded: int) -> PlanResult:
        result = PlanResult(True, path, self.grid.world_to_cell(path), 0.0, "", expanded, self.name)
        result.cost = result.length_m
        return result
