"""Perception skills on seeded synthetic RGB-D views (numpy ray caster, no simulator), against baselines.

Views: a desk top at 0.75 m seen from a head camera 1.30-1.45 m high, 640x480, 60 deg FOV; on it the drink,
the pringles (standing, or lying one time in four) and the apple at random places 0.6-1.5 m from the
camera, plus clutter of catalog colours that is no catalog object (an orange ball, a red box); random light
direction, white to slightly warm tint and ambient level; colour noise 1 %, depth noise 1 mm. Same seed, same views.

Figures (medians unless said otherwise):

* ``segmentation_ms``: :func:`segment_catalog` on a frame (all 3 catalog objects: one HSV conversion,
  inRange, opening/closing, connected components, centroids); baseline the course's per-object recipe
  (its own cvtColor, inRange, erode, dilate, findNonZero + mean) for the same objects; ``detection_ms``:
  segmentation + 3D centres of everything in view.
* ``centroid_error_mm``: our 3D centre against the truth for every detected catalog object with 0.6-1.5 m
  range; baseline: the mean of the region's points (the course's centroid). The error is a distance, so it is
  the same in the camera, base and map frames.
* ``precision`` / ``recall``: a detection is right when its label is the object's and it is within 3 cm;
  objects count when at least 150 of their pixels are visible. Without and with the recognizer.
* ``recognizer_accuracy``: on the colour regions of fresh views (labelled from the renderer's id image),
  the network trained on other seeds, against the colour range's name as the baseline.
"""
from __future__ import annotations

import importlib.util
import math
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from servicebot.house import ASSETS, load_catalog
from servicebot.skills.camera import CameraIntrinsics
from servicebot.skills.color_segmentation import segment_catalog
from servicebot.skills.object_detection import detect_objects, region_cloud, region_training_samples, up_in_camera
from servicebot.skills.recognizer import train_recognizer

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _course import course_mask  # noqa: E402
from _timing import median_ms  # noqa: E402

_SCENE = Path(__file__).resolve().parents[1] / "tests" / "skills" / "synthetic_scene.py"
_spec = importlib.util.spec_from_file_location("servicebot_synthetic_scene", _SCENE)
scene = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = scene  # dataclasses look their module up while the file runs
_spec.loader.exec_module(scene)

# The objects perception looks for; the catalog's clutter entries are for the sim-trained recognizer.
CATALOG = {n: t for n, t in load_catalog(ASSETS / "objects.yaml").items() if n in ("drink", "pringles", "apple")}
K = CameraIntrinsics.from_fov(640, 480, math.radians(60))
TABLE = scene.Table((0.2, 2.2), (-1.0, 1.0), 0.75)
NAMES = ("drink", "pringles", "apple")  # shape indices 0, 1, 2 in every view


def make_view(seed: int):
    """One seeded view: (bgr, depth, id image, T_world_camera, shapes); shapes 0-2 are the catalog objects."""
    rng = np.random.default_rng(seed)
    camera_height = rng.uniform(1.30, 1.45)
    # Object ranges 0.6-1.5 m: horizontal distances whose slant range falls inside.
    drop = camera_height - TABLE.z - 0.06
    horizontal_max = math.sqrt(1.45 ** 2 - drop ** 2)
    horizontal_min = math.sqrt(max(0.65 ** 2 - drop ** 2, 0.0)) + 0.05
    centre = rng.uniform(horizontal_min + 0.1, horizontal_max - 0.1)
    placed: list[tuple[float, float]] = []
    shapes = []

    def free_spot(radius):
        for _ in range(200):
            x = rng.uniform(max(centre - 0.3, horizontal_min), min(centre + 0.3, horizontal_max))
            y = rng.uniform(-0.3, 0.3) * x
            if all(math.hypot(x - px, y - py) > radius + pr + 0.01 for px, py, pr in placed):
                placed.append((x, y, radius))
                return x, y
        raise RuntimeError("no free spot")

    drink, pringles, apple = (CATALOG[n] for n in NAMES)
    x, y = free_spot(drink.radius)
    shapes.append(scene.Cylinder((x, y, TABLE.z + drink.height / 2), drink.radius, drink.height, drink.color))
    if rng.uniform() < 0.25:
        x, y = free_spot(pringles.height / 2)
        shapes.append(scene.Cylinder((x, y, TABLE.z + pringles.radius), pringles.radius, pringles.height,
                                     pringles.color, axis=str(rng.choice(["x", "y"]))))
    else:
        x, y = free_spot(pringles.radius)
        shapes.append(scene.Cylinder((x, y, TABLE.z + pringles.height / 2), pringles.radius, pringles.height,
                                     pringles.color))
    x, y = free_spot(apple.radius)
    shapes.append(scene.Sphere((x, y, TABLE.z + apple.radius), apple.radius, apple.color))
    # Clutter of catalog colours that is none of the catalog's objects.
    x, y = free_spot(0.05)
    shapes.append(scene.Sphere((x, y, TABLE.z + 0.05), 0.05, drink.color))
    if rng.uniform() < 0.5:
        x, y = free_spot(0.06)
        shapes.append(scene.Block((x, y, TABLE.z + 0.03), (0.08, 0.08, 0.06), apple.color))
    T = scene.look_at((0.0, 0.0, camera_height), (centre, 0.0, TABLE.z + 0.05))
    light = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.2, 1.0))
    tint = (1.0, rng.uniform(0.92, 1.0), rng.uniform(0.8, 1.0))  # white to slightly warm light
    bgr, depth, ids = scene.render(K, T, shapes, TABLE, light_direction=light, light_color=tint,
                                   ambient=rng.uniform(0.25, 0.5), depth_noise=0.001, color_noise=0.01,
                                   rng=seed)
    return bgr, depth, ids, T, shapes


def course_segmentation(bgr: np.ndarray, catalog) -> dict[str, tuple[float, float] | None]:
    """The course's recipe object by object: cvtColor, inRange, erode, dilate, findNonZero + mean."""
    out = {}
    for name, entry in catalog.items():
        nonzero = cv2.findNonZero(course_mask(bgr, entry))
        out[name] = None if nonzero is None else tuple(nonzero.reshape(-1, 2).mean(axis=0))
    return out


def evaluate(views, recognizer=None):
    """Precision, recall and centroid errors (ours, baseline) over the views."""
    true_pos = false_pos = present = 0
    ours_mm, baseline_mm = [], []
    for bgr, depth, ids, T, shapes in views:
        up = up_in_camera(T)
        truth = {name: scene.camera_frame_point(T, shapes[i].center) for i, name in enumerate(NAMES)}
        visible = {name for i, name in enumerate(NAMES) if (ids == i).sum() >= 150}
        present += len(visible)
        matched = set()
        for det in detect_objects(bgr, depth, K, CATALOG, up=up, recognizer=recognizer):
            error = np.linalg.norm(det.position - truth[det.label])
            if det.label not in matched and error < 0.03:
                matched.add(det.label)
                if det.label in visible:
                    true_pos += 1
                distance = np.linalg.norm(truth[det.label])
                if 0.6 <= distance <= 1.5 and not det.touches_border:
                    ours_mm.append(1e3 * error)
                    baseline_mm.append(1e3 * np.linalg.norm(det.surface_centroid - truth[det.label]))
            else:
                false_pos += 1
    detections = true_pos + false_pos
    return (true_pos / max(detections, 1), true_pos / max(present, 1), np.array(ours_mm), np.array(baseline_mm))


def training_set(seeds):
    features, labels = [], []
    for seed in seeds:
        bgr, depth, ids, T, _ = make_view(seed)
        f, l = region_training_samples(bgr, depth, K, CATALOG, up_in_camera(T), ids,
                                       {i: name for i, name in enumerate(NAMES)})
        features += f
        labels += l
    return np.array(features), labels


def run(quick: bool = False) -> dict:
    n_eval, n_train = (12, 12) if quick else (200, 120)
    views = [make_view(1000 + s) for s in range(n_eval)]
    repeats = 5 if quick else 20
    seg_ms = float(np.median([median_ms(lambda v=v: segment_catalog(v[0], CATALOG), repeats) for v in views[:10]]))
    course_ms = float(np.median([median_ms(lambda v=v: course_segmentation(v[0], CATALOG), repeats)
                                 for v in views[:10]]))
    det_ms = float(np.median([median_ms(lambda v=v: detect_objects(v[0], v[1], K, CATALOG, up=up_in_camera(v[3])),
                                        repeats) for v in views[:10]]))
    precision, recall, ours, baseline = evaluate(views)

    train_x, train_y = training_set(range(n_train))
    t0 = time.perf_counter()
    recognizer, history = train_recognizer(train_x, train_y, hidden=32, epochs=200, seed=0)
    train_s = time.perf_counter() - t0
    test_x, test_y = training_set(range(1000, 1000 + n_eval))  # the evaluation views: fresh to the network
    accuracy = recognizer.accuracy(test_x, test_y)
    precision_r, recall_r, ours_r, _ = evaluate(views, recognizer)
    colour_baseline = _colour_range_accuracy(views)
    return {
        "views": n_eval,
        "segmentation_ms": round(seg_ms, 2), "course_segmentation_ms": round(course_ms, 2),
        "segmentation_speedup": round(course_ms / seg_ms, 2),
        "detection_ms": round(det_ms, 2),
        "centroid_error_mm_median": round(float(np.median(ours)), 2),
        "centroid_error_mm_p95": round(float(np.percentile(ours, 95)), 2),
        "centroid_error_mm_max": round(float(ours.max()), 2),
        "centroid_within_1cm": round(float(np.mean(ours <= 10.0)), 4),
        "baseline_surface_centroid_error_mm_median": round(float(np.median(baseline)), 2),
        "centroids_measured": int(len(ours)),
        "precision": round(precision, 4), "recall": round(recall, 4),
        "precision_with_recognizer": round(precision_r, 4), "recall_with_recognizer": round(recall_r, 4),
        "centroid_error_mm_median_with_recognizer": round(float(np.median(ours_r)), 2),
        "recognizer_training_regions": int(len(train_y)), "recognizer_training_s": round(train_s, 2),
        "recognizer_accuracy": round(accuracy, 4), "recognizer_test_regions": int(len(test_y)),
        "colour_range_accuracy": round(colour_baseline, 4),
    }


def _colour_range_accuracy(views) -> float:
    """Label each colour region with its range's name (no 'none' possible): the recognizer's baseline."""
    right = total = 0
    for bgr, depth, ids, T, _ in views:
        for name, regions in segment_catalog(bgr, CATALOG, min_area=40).items():
            for region in regions:
                if len(region_cloud(region, depth, K).points) < 20:
                    continue  # region_training_samples skips these too
                labels, counts = np.unique(ids[region.mask], return_counts=True)
                best = int(labels[np.argmax(counts)])
                truth = NAMES[best] if 0 <= best < len(NAMES) and counts.max() >= 0.6 * region.area else "none"
                right += truth == name
                total += 1
    return right / max(total, 1)


if __name__ == "__main__":
    import json
    print(json.dumps(run(quick="--quick" in sys.argv)))
