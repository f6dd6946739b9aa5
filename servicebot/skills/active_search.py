"""Active search: where to point the head (pan, tilt) and turn the base until the object is in view.

The camera sees a 60 x 47 degree window; a desk seen from 0.6-1.5 m, or a room, is wider than that. The
search plans a sequence of views that tile the region of interest with some overlap and visits them in
an order that finds likely objects first:

* **tilt rows**: the angles below the horizon of the surface's near and far edges,
  ``atan2(camera_height - surface_height, distance)``, bound the band to cover; the fewest tilts whose
  vertical fields of view (minus the overlap) cover the band are spread evenly across it;
* **pan columns**: pans from the centre outwards (0, +s, -s, +2s, ...) with ``s`` the horizontal field of view
  minus the overlap, within the head's pan limits; each column visits its tilts, alternating top-down and
  bottom-up so the head never swings back;
* **base turns**: when every head view failed, the base turns by the width the head covered, and the sweep
  repeats, until the turns add up to a full circle.

:class:`ActiveSearch` is a pure planner: it never moves anything. The caller (the simulator loop or a
behaviour) asks :meth:`ActiveSearch.next_step` for a set-point, drives the head and base there, looks, and
reports whether the object was seen. The search ends as *found* or, when the plan runs out, *exhausted*.

Conventions (the robot's): head_pan about z, positive turns left; head_tilt positive looks up, so looking
down is negative; a base turn is a relative yaw, positive counter-clockwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HEAD_PAN_LIMITS = (-1.57, 1.57)
HEAD_TILT_LIMITS = (-1.2, 1.0)


@dataclass(frozen=True)
class SearchStep:
    """One view to take: head set-points (rad), the base turn to make first (rad, relative), and the
    base's yaw relative to where the search started (for the caller's bookkeeping)."""

    pan: float
    tilt: float
    base_turn: float = 0.0
    base_yaw: float = 0.0


def tilt_to_see(camera_height: float, target_height: float, horizontal_distance: float) -> float:
    """Head tilt that centres a point ``horizontal_distance`` ahead at ``target_height`` (negative: down)."""
    return -math.atan2(camera_height - target_height, horizontal_distance)


def surface_tilts(camera_height: float, surface_height: float, near: float, far: float, vertical_fov: float,
                  overlap: float = 0.15, tilt_limits: tuple[float, float] = HEAD_TILT_LIMITS) -> list[float]:
    """The fewest tilts whose views cover a surface from ``near`` to ``far`` metres ahead (far first)."""
    if not 0 < near <= far:
        raise ValueError(f"need 0 < near <= far, got near {near}, far {far}")
    low = tilt_to_see(camera_height, surface_height, near)  # most downward
    high = tilt_to_see(camera_height, surface_height, far)
    band = high - low
    usable = vertical_fov * (1 - overlap)
    if band <= usable:
        tilts = [(low + high) / 2]
    else:
        count = math.ceil((band - usable) / usable) + 1
        first, last = high - usable / 2, low + usable / 2
        tilts = list(np.linspace(first, last, count))
    return [float(np.clip(t, *tilt_limits)) for t in tilts]


def pan_sweep(horizontal_fov: float, pan_limits: tuple[float, float] = (-1.0, 1.0),
              overlap: float = 0.15) -> list[float]:
    """Pans from the centre outwards, one field of view (minus the overlap) apart, within ``pan_limits``.

    Where the next pan would pass a limit, a view at the limit is added only if it is more than a quarter
    step from the previous one (otherwise it would show almost nothing new).
    """
    step = horizontal_fov * (1 - overlap)
    low, high = pan_limits
    if low > high:
        raise ValueError(f"pan limits {pan_limits}: low must not exceed high")
    centre = float(np.clip(0.0, low, high))
    pans = [centre]
    k = 1
    while True:
        added = False
        for candidate in (centre + k * step, centre - k * step):
            clipped = float(np.clip(candidate, low, high))
            # A view clipped to a limit is kept when it still shows something new.
            if all(abs(clipped - p) > 0.25 * step for p in pans):
                pans.append(clipped)
                added = True
        if not added:
            break
        k += 1
    return pans


def plan_search(tilts: list[float], pans: list[float], base_turn: float, max_base_turns: int) -> list[SearchStep]:
    """The full sequence: every (pan, tilt) column by column, then a base turn and the same again."""
    steps: list[SearchStep] = []
    yaw = 0.0
    for turn_index in range(max_base_turns + 1):
        turn = 0.0 if turn_index == 0 else base_turn
        yaw += turn
        for column, pan in enumerate(pans):
            column_tilts = tilts if column % 2 == 0 else tilts[::-1]
            for tilt in column_tilts:
                steps.append(SearchStep(pan, tilt, turn, yaw))
                turn = 0.0  # only the first view after a turn carries it
    return steps


def look_at_pixel(pan: float, tilt: float, u: float, v: float, fx: float, fy: float, cx: float,
                  cy: float) -> tuple[float, float]:
    """Head set-points that bring pixel (u, v) of the current view to the image centre (first order:
    repeat after the head has moved to converge)."""
    return pan - math.atan2(u - cx, fx), tilt - math.atan2(v - cy, fy)


class ActiveSearch:
    """Serves a plan of views one at a time until the caller reports the object seen or the plan runs out.

    >>> search = ActiveSearch.for_surface(camera_height=1.4, surface_height=0.75, near=0.6, far=1.5,
    ...                                   horizontal_fov=1.047, vertical_fov=0.817)
    >>> step = search.next_step()            # drive the head/base there, look ...
    >>> step = search.next_step(seen=False)  # ... not there: the next view
    >>> search.next_step(seen=True) is None and search.status
    'found'
    """

    def __init__(self, steps: list[SearchStep]):
        if not steps:
            raise ValueError("an active search needs at least one view")
        self.steps = list(steps)
        self._next = 0
        self.status = "searching"  # "searching" | "found" | "exhausted"

    @classmethod
    def for_surface(cls, camera_height: float, surface_height: float, near: float, far: float,
                    horizontal_fov: float, vertical_fov: float, pan_limits: tuple[float, float] = (-1.0, 1.0),
                    tilt_limits: tuple[float, float] = HEAD_TILT_LIMITS, overlap: float = 0.15,
                    turn_base: bool = True) -> "ActiveSearch":
        """Tile a surface ahead with head views; if ``turn_base``, then turn the base around to full circle."""
        tilts = surface_tilts(camera_height, surface_height, near, far, vertical_fov, overlap, tilt_limits)
        pans = pan_sweep(horizontal_fov, pan_limits, overlap)
        covered = (max(pans) - min(pans)) + horizontal_fov * (1 - overlap)
        turns = max(math.ceil(2 * math.pi / covered) - 1, 0) if turn_base else 0
        base_turn = 2 * math.pi / (turns + 1)
        return cls(plan_search(tilts, pans, base_turn, turns))

    @property
    def views_taken(self) -> int:
        return self._next

    def next_step(self, seen: bool = False) -> SearchStep | None:
        """Report whether the last view showed the object; get the next view, or None when the search ends."""
        if self.status != "searching":
            return None
        if seen and self._next > 0:
            self.status = "found"
            return None
        if self._next >= len(self.steps):
            self.status = "exhausted"
            return None
        step = self.steps[self._next]
        self._next += 1
        return step
