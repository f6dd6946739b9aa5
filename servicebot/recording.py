"""Mission recordings for rerun (`servicebot replay FILE.rrd` opens them).

Everything goes on the ``sim_time`` timeline:

- ``world/house``: walls and furniture as boxes (once), ``map/occupancy``: the occupancy grid image
- ``world/robot/truth`` and ``world/robot/estimate``: the true pose against the robot's estimate
- ``world/scan``: laser hits placed with the estimated pose; ``world/particles`` when a filter runs
- ``world/path/planned`` and ``world/path/smoothed``, ``world/objects/<name>`` detections
- ``camera/rgb``, ``camera/depth`` for the frames perception looked at, with perception's segmentation
  (``camera/rgb/segmentation``) and labelled boxes (``camera/rgb/detections``) over the image
- ``joints/<name>`` scalars, ``gripper/contacts``: what each hand touches (a line when it changes)
- ``tree``: the behaviour tree with each node's status at each tick
- ``speech/out`` and ``speech/in`` as text, ``events`` as a text log

The recorder is tooling, like the scorer: it may show ground truth next to the robot's belief, and it
never feeds anything back to the robot.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
import rerun as rr

from servicebot.house import House, occupancy_map

#: rerun-sdk is pinned (pyproject): recordings are promised readable only by the next rerun version.
JOINT_LOG_PERIOD = 0.2  # s of sim time between joint-state samples
#: Poses and joint states are sampled every tick but sent in columns (rerun's send_columns) this often:
#: one call per entity for many rows costs a fraction of one log call per row.
COLUMN_FLUSH_PERIOD = 2.0  # s of sim time


def _z_quaternion(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


class Recorder:
    def __init__(self, path: str | Path, world, house: House):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.world = world
        self.stream = rr.RecordingStream("servicebot")
        self.stream.save(str(self.path))
        self._last_tree: tuple = ()
        self._last_joints = -1.0
        self._last_scan = -1.0
        self._poses: dict[str, tuple[list[int], list[list[float]]]] = {}  # entity -> (colour, rows t, x, y, yaw)
        self._joint_rows: list[tuple[float, np.ndarray]] = []
        self._joint_names: list[str] = []
        self._last_flush = 0.0
        self._last_contacts: dict[str, list[str]] | None = None
        self._class_names: list[str] = []
        self._log_house(house)

    def _time(self, t: float | None = None) -> None:
        self.stream.set_time("sim_time", duration=self.world.time if t is None else t)

    def _log_house(self, house: House) -> None:
        self._time(0.0)
        boxes = [(b.center, b.size, b.yaw) for b in house.walls] + [(f.box.center, f.box.size, f.box.yaw)
                                                                    for f in house.furniture]
        self.stream.log("world/house", rr.Boxes3D(
            centers=[[c[0], c[1], s[2] / 2] for c, s, _ in boxes], half_sizes=[[s[0] / 2, s[1] / 2, s[2] / 2]
                                                                             for _, s, _ in boxes],
            quaternions=[_z_quaternion(y) for _, _, y in boxes], colors=[[200, 200, 190]] * len(boxes)), static=True)
        grid = occupancy_map(house)
        image = np.full(grid.shape, 128, dtype=np.uint8)
        image[grid.data == 0] = 255
        image[grid.data == 100] = 0
        self.stream.log("map/occupancy", rr.Image(np.flipud(image)), static=True)
        names = list(house.locations)
        self.stream.log("world/locations", rr.Points3D([[*house.locations[n].pose[:2], 0.02] for n in names],
                                                       labels=names, radii=0.05, colors=[[60, 120, 220]]),
                        static=True)

    # --- per tick -----------------------------------------------------------------------------------
    def log_tick(self, root: py_trees.behaviour.Behaviour, t: float, truth_pose: np.ndarray | None = None,
                 estimate: np.ndarray | None = None) -> None:
        self._time(t)
        # The drawing only changes with a status (or a feedback message): compare those, draw on a change.
        signature = tuple((node.status, node.feedback_message) for node in root.iterate())
        if signature != self._last_tree:
            self._last_tree = signature
            self.stream.log("tree", rr.TextDocument(py_trees.display.unicode_tree(root, show_status=True)))
        truth_pose = self.world.robot.base_pose() if truth_pose is None else truth_pose
        self.log_pose("world/robot/truth", truth_pose, [40, 180, 60])
        if estimate is not None:
            self.log_pose("world/robot/estimate", estimate, [230, 120, 30])
        scan = self.world.sensors.scan
        if scan is not None and scan.stamp != self._last_scan:
            self._last_scan = scan.stamp
            pose = estimate if estimate is not None else truth_pose
            pts = scan.points()
            c, s = math.cos(pose[2]), math.sin(pose[2])
            world_pts = pts @ np.array([[c, s], [-s, c]]) + pose[:2]
            self.stream.log("world/scan", rr.Points3D(np.c_[world_pts, np.full(len(world_pts), 0.44)],
                                                      radii=0.02, colors=[[220, 40, 40]]))
        if t - self._last_joints >= JOINT_LOG_PERIOD:
            self._last_joints = t
            joints = self.world.robot.joint_state(t)
            self._joint_names = list(joints.names)
            self._joint_rows.append((t, np.array(joints.position, dtype=float)))
            contacts = self.world.gripper_contacts()
            if contacts != self._last_contacts:  # a text line when a hand starts or stops touching something
                self._last_contacts = contacts
                self.log_contacts([f"{side}: {', '.join(names)}" for side, names in contacts.items() if names])
        if t - self._last_flush >= COLUMN_FLUSH_PERIOD:
            self.flush_columns()

    def log_pose(self, entity: str, pose: np.ndarray, color: list[int]) -> None:
        """A pose arrow (sent with the next column flush)."""
        rows = self._poses.setdefault(entity, (color, []))[1]
        rows.append([self.world.time, *(float(v) for v in pose[:3])])

    def flush_columns(self) -> None:
        """Send the sampled poses and joint states, one column batch per entity."""
        self._last_flush = self.world.time
        for entity, (color, rows) in self._poses.items():
            if not rows:
                continue
            data = np.asarray(rows)
            yaw = data[:, 3]
            origins = np.c_[data[:, 1:3], np.full(len(data), 0.05)]
            vectors = np.c_[0.4 * np.cos(yaw), 0.4 * np.sin(yaw), np.zeros(len(data))]
            self.stream.send_columns(entity, indexes=[rr.TimeColumn("sim_time", duration=data[:, 0])],
                                     columns=rr.Arrows3D.columns(origins=origins, vectors=vectors,
                                                                 colors=[color] * len(data)))
            rows.clear()
        if self._joint_rows:
            times = [t for t, _ in self._joint_rows]
            values = np.array([q for _, q in self._joint_rows])
            for i, name in enumerate(self._joint_names):
                self.stream.send_columns(f"joints/{name}", indexes=[rr.TimeColumn("sim_time", duration=times)],
                                         columns=rr.Scalars.columns(scalars=values[:, i]))
            self._joint_rows.clear()

    # --- what behaviours and skills report ----------------------------------------------------------
    def log_event(self, event: Any) -> None:
        self._time(event.time)
        detail = ", ".join(f"{k}={v}" for k, v in event.data.items())
        self.stream.log("events", rr.TextLog(f"{event.kind}: {detail}"))
        if event.kind == "say":
            self.stream.log("speech/out", rr.TextLog(str(event.data.get("text", ""))))
        elif event.kind == "heard":
            self.stream.log("speech/in", rr.TextLog(str(event.data.get("text", ""))))

    def log_path(self, name: str, points: np.ndarray, color: list[int]) -> None:
        self._time()
        pts = np.asarray(points, dtype=float)
        self.stream.log(f"world/path/{name}", rr.LineStrips3D([np.c_[pts, np.full(len(pts), 0.03)]],
                                                              colors=[color], radii=0.02))

    def log_particles(self, particles: np.ndarray) -> None:
        self._time()
        p = np.asarray(particles)
        self.stream.log("world/particles", rr.Points3D(np.c_[p[:, :2], np.full(len(p), 0.01)], radii=0.015,
                                                       colors=[[150, 80, 200]]))

    def log_camera(self, rgb: np.ndarray, depth: np.ndarray | None = None, segmentation: np.ndarray | None = None,
                   boxes: list[tuple[tuple[int, int, int, int], str]] | None = None,
                   class_names: list[str] | None = None) -> None:
        """A camera frame, with perception's own segmentation (class ids, 0 = nothing) and labelled boxes
        (x, y, width, height in pixels) drawn over it in the viewer."""
        self._time()
        if class_names is not None and class_names != self._class_names:
            self._class_names = list(class_names)
            self.stream.log("camera", rr.AnnotationContext([(i + 1, name) for i, name in enumerate(class_names)]),
                            static=True)
        self.stream.log("camera/rgb", rr.Image(rgb))
        if depth is not None:
            self.stream.log("camera/depth", rr.DepthImage(depth, meter=1.0))
        if segmentation is not None:
            self.stream.log("camera/rgb/segmentation", rr.SegmentationImage(segmentation.astype(np.uint16),
                                                                            opacity=0.5))
        if boxes is not None:
            self.stream.log("camera/rgb/detections", rr.Boxes2D(array=[list(b) for b, _ in boxes] or np.zeros((0, 4)),
                                                                array_format=rr.Box2DFormat.XYWH,
                                                                labels=[label for _, label in boxes]))

    def log_detection(self, name: str, position: np.ndarray) -> None:
        self._time()
        self.stream.log(f"world/objects/{name}", rr.Points3D([position], radii=0.04, labels=[name],
                                                             colors=[[250, 200, 0]]))

    def log_contacts(self, contacts: list[str]) -> None:
        self._time()
        self.stream.log("gripper/contacts", rr.TextLog(", ".join(contacts) or "none"))

    def close(self) -> None:
        self.flush_columns()
        self.stream.flush()
        self.stream.disconnect()
