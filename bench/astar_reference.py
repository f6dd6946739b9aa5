"""The baseline for bench/astar.py: a plain pure-Python heapq A*, the way it is usually written.

Same graph and costs as servicebot.skills.astar.AStarPlanner (free cells, 4 or 8 neighbours, step length
in cells plus the cost-map value of the cell entered, same heuristics) but on Python lists with a dict of
g-values and a closed set - no numpy in the loop, so it is a fair pure-Python reference, not a straw man.
"""
from __future__ import annotations

import heapq
import math

SQRT2 = math.sqrt(2.0)


def astar(free: list[list[bool]], cost: list[list[float]], start: tuple[int, int], goal: tuple[int, int],
          connectivity: int = 8, heuristic: str = "euclidean") -> tuple[float, list[tuple[int, int]]]:
    """Return (cost, path of (row, col)) or (inf, []) when the goal cannot be reached."""
    rows, cols = len(free), len(free[0])
    if connectivity == 4:
        moves = [(-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0)]
    else:
        moves = [(-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
                 (-1, -1, SQRT2), (-1, 1, SQRT2), (1, -1, SQRT2), (1, 1, SQRT2)]
    gr, gc = goal

    def h(r: int, c: int) -> float:
        if heuristic == "manhattan":
            return abs(r - gr) + abs(c - gc)
        if heuristic == "euclidean":
            return math.hypot(r - gr, c - gc)
        if heuristic == "octile":
            a, b = abs(r - gr), abs(c - gc)
            return max(a, b) + (SQRT2 - 1.0) * min(a, b)
        return 0.0

    if not (free[start[0]][start[1]] and free[goal[0]][goal[1]]):
        return math.inf, []
    g = {start: 0.0}
    parent = {start: None}
    closed = set()
    counter = 0
    heap = [(h(*start), counter, start)]
    while heap:
        _, _, node = heapq.heappop(heap)
        if node in closed:
            continue
        if node == goal:
            path = []
            while node is not None:
                path.append(node)
                node = parent[node]
            return g[goal], path[::-1]
        closed.add(node)
        r, c = node
        g_node = g[node]
        for dr, dc, step in moves:
            nr, nc = r + dr, c + dc
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols or not free[nr][nc]:
                continue
            neighbour = (nr, nc)
            if neighbour in closed:
                continue
            new_g = g_node + step + cost[nr][nc]
            if new_g < g.get(neighbour, math.inf):
                g[neighbour] = new_g
                parent[neighbour] = node
                counter += 1
                heapq.heappush(heap, (new_g + h(nr, nc), counter, neighbour))
    return math.inf, []
