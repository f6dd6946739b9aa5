"""Perception as missions use it: the trained recognizer, which catalog objects it names, frames -> detections.

The skills (:mod:`servicebot.skills.object_detection`, :mod:`servicebot.skills.recognizer`) work on numpy
arrays. This module ties them to the project's files and frames:

* the recognizer's weights live in ``assets/recognizer.npz`` with ``assets/recognizer.json`` (how they were
  made: command, seed, views, accuracy); ``servicebot train-recognizer`` writes both (:func:`train_from_sim`);
* the *targets* are the catalog objects a task can ask for; the catalog's *clutter* (:data:`CLUTTER`: things in
  the targets' colours) exists so the recognizer learns to reject it as ``"none"``;
* :func:`detect` runs detection on one camera frame and puts every centre in the base frame and, given the
  robot's pose, the map frame.
* the *operating point* (the probability from which a region is named, :func:`operating_confidence`) is
  chosen by training on held-out training views (cross-validation over views, :func:`choose_operating_point`:
  fewest wrong + missed regions) and stored with the weights; never on the benchmark's views.

``train_from_sim`` renders views in the simulator (:mod:`servicebot.sim.perception_views`) and so is tooling,
like the scorer: it may read ground truth (the renderer's object ids) to label what it trains on.
"""
from __future__ import annotations

import json
import math
import time
from functools import lru_cache
from pathlib import Path
from typing import Mapping

import numpy as np

from servicebot.house import ASSETS, House
from servicebot.messages import RGBDImage
from servicebot.skills.object_detection import Detection, detect_in_frame, region_training_samples, up_in_camera
from servicebot.skills.recognizer import Recognizer, train_recognizer

RECOGNIZER_PATH = ASSETS / "recognizer.npz"
RECOGNIZER_INFO = ASSETS / "recognizer.json"
#: Catalog entries that are clutter: perception must say "none" to them, never name them.
CLUTTER = ("orange ball", "red box", "yellow box")
NONE_LABEL = "none"
#: Colour regions smaller than this (px) are not named: an object 1.5 m away covers about 1000 px, and the
#: few pixels of a sliver or a highlight say too little about hue and shape.
MIN_REGION_PX = 100
#: The recognizer probability from which a region counts as a detection (the robot's operating point) when
#: the weights carry none of their own (:func:`operating_confidence`).
MIN_CONFIDENCE = 0.6
#: Folds of the cross-validation (over training views) that measures the operating curve.
OPERATING_FOLDS = 5
#: Training views show the pringles lying more often than scenes do, so the network sees enough of them.
TRAINING_LYING_PROBABILITY = 0.3


@lru_cache(maxsize=4)
def _load(path: str, mtime: float) -> Recognizer:
    return Recognizer.load(path)


def load_recognizer(path: str | Path | None = None) -> Recognizer | None:
    """The trained recognizer (default ``assets/recognizer.npz``), or None when there is no weights file."""
    path = Path(path) if path is not None else RECOGNIZER_PATH
    if not path.is_file():
        return None
    return _load(str(path), path.stat().st_mtime)


def target_names(catalog: Mapping[str, object], recognizer: Recognizer | None = None) -> list[str]:
    """The catalog objects perception looks for: those the recognizer names (or, without one, every
    catalog entry that is not clutter)."""
    if recognizer is not None:
        return [c for c in recognizer.classes if c in catalog]
    return [n for n in catalog if n not in CLUTTER]


def target_catalog(catalog: Mapping[str, object], recognizer: Recognizer | None = None) -> dict[str, object]:
    return {n: catalog[n] for n in target_names(catalog, recognizer)}


def pose_matrix(x: float, y: float, yaw: float) -> np.ndarray:
    """4x4 transform base_link -> map of a planar pose."""
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 3] = x, y
    return T


def operating_confidence(recognizer: Recognizer | None) -> float:
    """The probability from which the recognizer's best class counts as a detection: the operating point
    its training chose on held-out views (``min_confidence`` in the weights file), else ``MIN_CONFIDENCE``."""
    if recognizer is not None and recognizer.min_confidence is not None:
        return recognizer.min_confidence
    return MIN_CONFIDENCE


def detect(image: RGBDImage, catalog: Mapping[str, object], recognizer: Recognizer | None = None,
           map_pose: tuple[float, float, float] | None = None,
           min_confidence: float | None = None) -> list[Detection]:
    """Every target object in one camera frame, most confident first, with centres in the base frame (and
    the map frame when ``map_pose``, the robot's (x, y, yaw), is given). ``min_confidence`` defaults to
    :func:`operating_confidence` of the recognizer."""
    if min_confidence is None:
        min_confidence = operating_confidence(recognizer)
    targets = target_catalog(catalog, recognizer)
    T_map_base = pose_matrix(*map_pose) if map_pose is not None else None
    return detect_in_frame(image.bgr, image.depth, image.intrinsics, targets, image.base_from_camera, T_map_base,
                           recognizer=recognizer, min_confidence=min_confidence, min_area=MIN_REGION_PX)


# --- training on simulator renders ----------------------------------------------------------------------
def view_samples(view, targets: Mapping[str, object]) -> tuple[list[np.ndarray], list[str]]:
    """Features and labels of every colour region of a staged view (clutter and unknown pixels: "none")."""
    image = view.image
    names = {body: name for body, name in view.names_by_id.items() if name in targets}
    return region_training_samples(image.bgr, image.depth, image.intrinsics, targets,
                                   up_in_camera(image.base_from_camera), view.segmentation, names,
                                   none_label=NONE_LABEL, min_area=MIN_REGION_PX)


def sample_views(house: House, seed: int, views: int, clutter: tuple[str, ...] = CLUTTER,
                 return_view_index: bool = False, **staging):
    """(features (N, F), labels) of ``views`` seeded sim renders with clutter and random light (``staging``:
    options of :meth:`~servicebot.sim.perception_views.ViewStager.stage`); with ``return_view_index`` also
    the index of the view each region came from (N,), so that splits keep a view's regions together."""
    from servicebot.sim.perception_views import ViewStager, seeded_views

    targets = {n: house.catalog[n] for n in house.catalog if n not in clutter}
    features, labels, view_index = [], [], []
    with ViewStager(house, clutter, seed=seed) as stager:
        for i, view in enumerate(seeded_views(stager, seed, views, **staging)):
            f, l = view_samples(view, targets)
            features += f
            labels += l
            view_index += [i] * len(l)
    if return_view_index:
        return np.array(features), labels, np.array(view_index, dtype=int)
    return np.array(features), labels


def held_out_probabilities(features: np.ndarray, labels, view_index: np.ndarray, classes: tuple[str, ...],
                           folds: int = 5, seed: int = 0, **training) -> np.ndarray:
    """Class probabilities (N, C) of every training region from a network that did not see its view:
    ``folds``-fold cross-validation over views (view i in fold i % folds), each fold's network trained
    like the final one (``training``: options of :func:`train_recognizer`)."""
    probabilities = np.zeros((len(labels), len(classes)))
    labels = np.asarray(labels)
    fold_of = view_index % folds
    for fold in range(folds):
        held = fold_of == fold
        network, _ = train_recognizer(features[~held], labels[~held], seed=seed, classes=classes, **training)
        probabilities[held] = network.probabilities(features[held])
    return probabilities


def operating_curve(probabilities: np.ndarray, labels, classes: tuple[str, ...],
                    thresholds=np.round(np.arange(0.5, 0.991, 0.01), 2)) -> list[dict]:
    """Region-level precision and recall of "name the region when its best class is a target with
    probability >= t" for each threshold t (held-out probabilities: what fresh views would get)."""
    labels = np.asarray(labels)
    best = np.argmax(probabilities, axis=1)
    best_p = probabilities[np.arange(len(labels)), best]
    named = np.array([classes[i] for i in best])
    is_target = labels != NONE_LABEL
    curve = []
    for t in thresholds:
        detected = (named != NONE_LABEL) & (best_p >= t)
        right = detected & (named == labels)
        curve.append({"threshold": float(t), "precision": float(right.sum() / max(detected.sum(), 1)),
                      "recall": float(right.sum() / max(is_target.sum(), 1)), "wrong": int((detected & ~right).sum()),
                      "missed": int((is_target & ~right).sum())})
    return curve


def choose_operating_point(curve: list[dict]) -> dict:
    """The operating point of a held-out :func:`operating_curve`: the threshold with the fewest errors, a
    region named wrongly and a target region missed counting the same (lowest threshold on ties).

    A threshold only pays when it drops more wrong names than right ones; on held-out views of this
    recognizer the wrongly named regions are mostly confident ones (a half-hidden box looks like a part of
    a can), so the point stays near the default instead of buying a little precision with recall."""
    return min(curve, key=lambda c: (c["wrong"] + c["missed"], c["threshold"]))


def train_from_sim(house: House, seed: int = 0, views: int = 1200, test_views: int = 100, hidden: int = 48,
                   epochs: int = 300, folds: int = OPERATING_FOLDS) -> tuple[Recognizer, dict]:
    """Render ``views`` training views (seed ``seed``) and ``test_views`` fresh ones (seed ``seed + 1``),
    train the network on the first, measure it on the second. Returns the network and what to record.

    The operating point (the probability from which a region is named) is chosen on the training renders
    only: ``folds``-fold cross-validation over the training views gives every training region a
    probability from a network that never saw its view, and :func:`choose_operating_point` reads the
    threshold off that held-out curve (``folds`` 0: no choice, the weights keep ``MIN_CONFIDENCE``)."""
    t0 = time.perf_counter()
    train_x, train_y, train_view = sample_views(house, seed, views, return_view_index=True,
                                                lying_probability=TRAINING_LYING_PROBABILITY)
    test_x, test_y = sample_views(house, seed + 1, test_views)
    render_s = time.perf_counter() - t0
    targets = sorted({*train_y} - {NONE_LABEL})
    classes = tuple(targets + [NONE_LABEL])
    t0 = time.perf_counter()
    recognizer, history = train_recognizer(train_x, train_y, hidden=hidden, epochs=epochs, seed=seed, classes=classes)
    train_s = time.perf_counter() - t0
    operating = {}
    if folds >= 2:
        t0 = time.perf_counter()
        held = held_out_probabilities(train_x, train_y, train_view, classes, folds, seed, hidden=hidden,
                                      epochs=epochs)
        curve = operating_curve(held, train_y, classes)
        point = choose_operating_point(curve)
        recognizer.min_confidence = point["threshold"]
        at_default = min(curve, key=lambda c: abs(c["threshold"] - MIN_CONFIDENCE))
        operating = {"operating_point": point,
                     "operating_point_rule": "fewest held-out wrong + missed regions (lowest threshold on ties)",
                     "operating_folds": folds, "held_out_at_default": at_default,
                     "held_out_curve": [c for c in curve if round(c["threshold"] * 100) % 5 == 0],
                     "cross_validation_s": round(time.perf_counter() - t0, 1)}
    info = {
        "seed": seed, "views": views, "test_views": test_views, "test_seed": seed + 1,
        "classes": list(classes), "clutter": list(CLUTTER), "hidden": hidden, "epochs": epochs,
        "training_regions": int(len(train_y)), "test_regions": int(len(test_y)),
        "regions_per_class": {c: int(sum(1 for y in train_y if y == c)) for c in classes},
        "train_accuracy": round(history.train_accuracy, 4),
        "test_accuracy": round(recognizer.accuracy(test_x, test_y), 4) if len(test_y) else None,
        "final_loss": round(history.losses[-1], 5),
        "render_s": round(render_s, 1), "train_s": round(train_s, 1), **operating,
    }
    return recognizer, info


def save_recognizer(recognizer: Recognizer, info: dict, path: Path = RECOGNIZER_PATH,
                    info_path: Path = RECOGNIZER_INFO) -> None:
    recognizer.save(path)
    info_path.write_text(json.dumps(info, indent=2) + "\n")
