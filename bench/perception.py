"""Perception on simulator renders: the issue's figures, each against its baseline in the same run.

Views: :class:`~servicebot.sim.perception_views.ViewStager` renders the house's surfaces (desk, dining table,
kitchen counter, low table, shelf) with a random subset of the drink, pringles and apple plus 1-3 pieces of
clutter in their colours (orange ball, red box, yellow box), the robot 0-0.55 m back from the surface's
location, the head aimed at a random point of it (objects cut by the border happen), random light
direction. Seeds 2000+ (the recognizer was trained on seeds 0 and 1: these views are fresh to it); ``run(seed=5000)``
or ``python bench/perception.py --seed=5000`` gives a second, disjoint range to check that nothing was tuned
to the first.

Figures (medians unless said otherwise):

* ``centroid_error_mm_*``: the detected centre against the true centre **in base_link**, for every correctly
  detected object 0.6-1.5 m from the camera, whole in the image (not cut by the border, not occluded);
  baseline: the mean of the region's points (the course's centroid);
* ``precision`` / ``recall`` over ``views``: a detection is right when it names an object on that surface and
  at least half of its mask lies on that object (``precision_3d_within_3cm`` also asks its centre to be
  within 3 cm: objects cut by the border miss that more often); an object counts as present when at least
  150 of its pixels are visible. With the trained recognizer at the robot's operating point (the probability
  its training chose on held-out *training* views and stored with the weights, 0.6 without one) and, as the baseline, without it (colour range + size check);
* ``recognizer_accuracy``: labels of every colour region of the views (truth from the renderer's object ids;
  clutter and stray pixels are "none"), against naming each region after its colour range;
* ``segmentation_centroid_ms``: one 640x480 frame, HSV segmentation of the three target colours (opening,
  closing, connected components) and each region's 3D centroid from depth; baseline the course's recipe
  (cvtColor, inRange, erode, dilate, findNonZero per object, then the centroid of the whole frame's cloud
  under the mask); ``detection_ms``: the full detection (depth split, shape fit, recognizer) per frame.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from servicebot.house import load_house
from servicebot.perception import (CLUTTER, NONE_LABEL, detect, load_recognizer, operating_confidence, target_catalog,
                                   view_samples)
from servicebot.skills.color_segmentation import segment_catalog
from servicebot.skills.object_detection import region_cloud
from servicebot.skills.point_cloud import organized_cloud, transform_points

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _course import course_mask  # noqa: E402
from _timing import median_ms  # noqa: E402

SEED = 2000
MATCH_M = 0.03
MIN_VISIBLE_PX = 150


def course_recipe(bgr, depth, intrinsics, catalog):
    """The course's per-object recipe, with the 3D centroid of the whole frame's cloud under the mask."""
    out = {}
    cloud = None
    for name, entry in catalog.items():
        mask = course_mask(bgr, entry)
        nonzero = cv2.findNonZero(mask)
        if nonzero is None:
            out[name] = None
            continue
        if cloud is None:
            cloud = organized_cloud(depth, intrinsics)
        points = cloud[mask > 0]
        points = points[np.isfinite(points).all(axis=1)]
        out[name] = points.mean(axis=0) if len(points) else None
    return out


def ours_segmentation_centroid(bgr, depth, intrinsics, catalog):
    out = {}
    for name, regions in segment_catalog(bgr, catalog, min_area=40).items():
        out[name] = [region_cloud(r, depth, intrinsics).points.mean(axis=0) for r in regions]
    return out


def score(views, world_ids, catalog, recognizer) -> dict:
    """Detection counts and centre errors over the views.

    A detection is *right* when it names an object staged in that view and at least half of its mask lies
    on that object (the usual image-space match), each object matched once; it is *right in 3D* when its
    centre is also within 3 cm of the true one. Centre errors (ours, baseline) are in mm for right
    detections of whole objects (not cut by the border, not occluded) 0.6-1.5 m from the camera.
    """
    right = right_3d = wrong = present = found = 0
    ours, baseline, wrong_detail = [], [], []
    names_by_id = {i: n for n, i in world_ids.items()}
    for view in views:
        staged = [n for n in view.centres_map if n not in CLUTTER]
        visible = {n for n in staged if view.visible_pixels(n, world_ids) >= MIN_VISIBLE_PX}
        present += len(visible)
        matched = set()
        image = view.image
        for det in detect(image, catalog, recognizer):
            on_object = det.label in staged and (view.segmentation[det.mask] == world_ids[det.label]).mean() >= 0.5
            if not on_object or det.label in matched:
                wrong += 1
                ids, counts = np.unique(view.segmentation[det.mask], return_counts=True)
                wrong_detail.append({"label": det.label, "confidence": round(det.confidence, 3),
                                     "mostly_on": names_by_id.get(int(ids[np.argmax(counts)]), "background"),
                                     "area_px": det.area_px, "touches_border": det.touches_border,
                                     "occluded": det.occluded})
                continue
            matched.add(det.label)
            right += 1
            found += det.label in visible
            truth = view.centre_in_base(det.label)
            error = float(np.linalg.norm(det.position_base - truth))
            right_3d += error < MATCH_M
            distance = float(np.linalg.norm(truth - image.base_from_camera[:3, 3]))
            if 0.6 <= distance <= 1.5 and not det.touches_border and not det.occluded:
                ours.append(1e3 * error)
                surface = transform_points(image.base_from_camera, det.surface_centroid)
                baseline.append(1e3 * float(np.linalg.norm(surface - truth)))
    detections = max(right + wrong, 1)
    return {"precision": right / detections, "recall": found / max(present, 1),
            "precision_3d": right_3d / detections, "right": right, "wrong": wrong, "present": present,
            "ours": np.array(ours), "baseline": np.array(baseline), "wrong_detail": wrong_detail}


def colour_range_accuracy(views, world_ids, targets) -> float:
    """Name each colour region after its range (it can never say "none"): the recognizer's baseline."""
    ids_to_name = {world_ids[n]: n for n in targets}
    right = total = 0
    for view in views:
        image = view.image
        for name, regions in segment_catalog(image.bgr, targets, min_area=40).items():
            for region in regions:
                if len(region_cloud(region, image.depth, image.intrinsics).points) < 20:
                    continue  # the training samples skip these too
                ids, counts = np.unique(view.segmentation[region.mask], return_counts=True)
                best = int(ids[np.argmax(counts)])
                truth = ids_to_name.get(best, NONE_LABEL) if counts.max() >= 0.6 * region.area else NONE_LABEL
                right += truth == name
                total += 1
    return right / max(total, 1)


def stats(values: np.ndarray, prefix: str) -> dict:
    if len(values) == 0:
        return {f"{prefix}_median": None}
    return {f"{prefix}_median": round(float(np.median(values)), 2),
            f"{prefix}_p95": round(float(np.percentile(values, 95)), 2),
            f"{prefix}_max": round(float(values.max()), 2)}


def run(quick: bool = False, seed: int = SEED, view_count: int | None = None) -> dict:
    """The figures over ``view_count`` (default 200, 12 when ``quick``) views of seed ``seed`` (default
    2000; any seed other than the recognizer's training seeds gives fresh views, e.g. 5000 as a second
    range)."""
    from servicebot.sim.perception_views import ViewStager, seeded_views

    n_views = view_count if view_count is not None else 12 if quick else 200
    house = load_house()
    recognizer = load_recognizer()
    if recognizer is None:
        raise RuntimeError("no assets/recognizer.npz: run `servicebot train-recognizer` first")
    catalog = house.catalog
    targets = target_catalog(catalog, recognizer)
    with ViewStager(house, CLUTTER, seed=seed) as stager:
        t0 = time.perf_counter()
        views = list(seeded_views(stager, seed, n_views))
        render_ms = 1e3 * (time.perf_counter() - t0) / n_views
        world_ids = dict(stager.world.object_ids)
    with_recognizer = score(views, world_ids, catalog, recognizer)
    colour_only = score(views, world_ids, catalog, None)
    ours_r, base_r = with_recognizer["ours"], with_recognizer["baseline"]

    features, labels = [], []
    for view in views:
        f, l = view_samples(view, targets)
        features += f
        labels += l
    accuracy = recognizer.accuracy(np.array(features), labels)
    colour_accuracy = colour_range_accuracy(views, world_ids, targets)

    repeats = 3 if quick else 5
    frames = views[:8 if quick else 20]
    seg_ms = float(np.median([median_ms(lambda v=v: ours_segmentation_centroid(
        v.image.bgr, v.image.depth, v.image.intrinsics, targets), repeats) for v in frames]))
    course_ms = float(np.median([median_ms(lambda v=v: course_recipe(
        v.image.bgr, v.image.depth, v.image.intrinsics, targets), repeats) for v in frames]))
    detection_ms = float(np.median([median_ms(lambda v=v: detect(v.image, catalog, recognizer), repeats)
                                    for v in frames]))
    out = {
        "seed": seed, "views": n_views, "objects_present": with_recognizer["present"],
        **stats(ours_r, "centroid_error_mm"),
        "centroid_within_1cm": round(float(np.mean(ours_r <= 10.0)), 4) if len(ours_r) else None,
        "centroids_measured": int(len(ours_r)),
        **stats(base_r, "baseline_surface_centroid_error_mm"),
        "centroid_error_ratio_baseline_over_ours": (round(float(np.median(base_r) / np.median(ours_r)), 1)
                                                    if len(ours_r) else None),
        "operating_point": operating_confidence(recognizer),
        "precision": round(with_recognizer["precision"], 4), "recall": round(with_recognizer["recall"], 4),
        "precision_3d_within_3cm": round(with_recognizer["precision_3d"], 4),
        "right_detections": with_recognizer["right"], "wrong_detections": with_recognizer["wrong"],
        "wrong_detection_details": with_recognizer["wrong_detail"],
        "baseline_precision_without_recognizer": round(colour_only["precision"], 4),
        "baseline_recall_without_recognizer": round(colour_only["recall"], 4),
        "baseline_wrong_detections_without_recognizer": colour_only["wrong"],
        "recognizer_accuracy": round(accuracy, 4), "recognizer_regions": len(labels),
        "baseline_colour_range_accuracy": round(colour_accuracy, 4),
        "segmentation_centroid_ms": round(seg_ms, 2), "baseline_course_recipe_ms": round(course_ms, 2),
        "segmentation_speedup": round(course_ms / seg_ms, 2),
        "detection_ms": round(detection_ms, 2),
        "render_ms_per_view": round(render_ms, 1),
    }
    return out


if __name__ == "__main__":
    import json
    seeds = [int(a.split("=", 1)[1]) for a in sys.argv[1:] if a.startswith("--seed=")]
    print(json.dumps(run(quick="--quick" in sys.argv, seed=seeds[0] if seeds else SEED)))
