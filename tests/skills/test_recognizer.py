"""The numpy neural network: backpropagation against finite differences, learning, save/load, and telling
close colours apart on rendered regions."""
import math

import numpy as np
import pytest

from servicebot.skills.camera import CameraIntrinsics
from servicebot.skills.color_segmentation import bgr_to_hsv
from servicebot.skills.point_cloud import organized_cloud, region_points
from servicebot.skills.recognizer import (FEATURE_COUNT, FEATURE_NAMES, Parameters, Recognizer, init_parameters,
                                          loss_and_gradients, region_features, train_recognizer)

from synthetic_scene import Cylinder, Sphere, Table, look_at, render


def test_backprop_matches_finite_differences():
    rng = np.random.default_rng(0)
    params = init_parameters(5, 4, 3, rng)
    x = rng.normal(size=(7, 5))
    y = rng.integers(0, 3, 7)
    _, grads = loss_and_gradients(params, x, y, weight_decay=0.01)
    eps = 1e-6
    for name in ("W1", "b1", "W2", "b2"):
        weights = getattr(params, name)
        numeric = np.zeros_like(weights)
        for index in np.ndindex(weights.shape):
            saved = weights[index]
            weights[index] = saved + eps
            plus, _ = loss_and_gradients(params, x, y, 0.01)
            weights[index] = saved - eps
            minus, _ = loss_and_gradients(params, x, y, 0.01)
            weights[index] = saved
            numeric[index] = (plus - minus) / (2 * eps)
        analytic = getattr(grads, name)
        relative = np.abs(numeric - analytic).max() / max(np.abs(numeric).max(), 1e-8)
        assert relative < 1e-6, name


def blobs(rng, per_class, classes=("a", "b", "c"), dims=6):
    centres = rng.normal(0, 3, size=(len(classes), dims))
    x = np.vstack([rng.normal(c, 1.0, size=(per_class, dims)) for c in centres])
    y = np.repeat(classes, per_class)
    return x, y, centres


def test_learns_a_separable_problem():
    rng = np.random.default_rng(1)
    x, y, centres = blobs(rng, 100)
    recognizer, history = train_recognizer(x, y, hidden=16, epochs=60, seed=4)
    assert history.losses[-1] < 0.2 * history.losses[0]
    assert history.train_accuracy >= 0.98
    fresh = np.vstack([rng.normal(c, 1.0, size=(50, 6)) for c in centres])
    assert recognizer.accuracy(fresh, np.repeat(("a", "b", "c"), 50)) >= 0.97
    label, confidence = recognizer.classify(centres[1])
    assert label == "b" and confidence > 0.9


def test_xor_needs_the_hidden_layer():
    """XOR is not linearly separable: the hidden layer with backprop must solve it."""
    rng = np.random.default_rng(2)
    x = rng.uniform(-1, 1, size=(400, 2))
    y = np.where((x[:, 0] > 0) ^ (x[:, 1] > 0), "odd", "even")
    recognizer, history = train_recognizer(x, y, hidden=16, epochs=150, learning_rate=0.02, seed=0)
    assert history.train_accuracy >= 0.95


def test_same_seed_same_network_and_save_load_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    x, y, _ = blobs(rng, 30)
    a, _ = train_recognizer(x, y, hidden=8, epochs=20, seed=11)
    b, _ = train_recognizer(x, y, hidden=8, epochs=20, seed=11)
    c, _ = train_recognizer(x, y, hidden=8, epochs=20, seed=12)
    assert np.array_equal(a.params.W1, b.params.W1)
    assert not np.array_equal(a.params.W1, c.params.W1)
    path = tmp_path / "recognizer.npz"
    a.save(path)
    loaded = Recognizer.load(path)
    assert loaded.classes == ("a", "b", "c")
    assert np.array_equal(loaded.probabilities(x), a.probabilities(x))
    assert loaded.min_confidence is None  # no operating point chosen: the caller's default applies
    a.min_confidence = 0.73
    a.save(path)
    assert Recognizer.load(path).min_confidence == 0.73


def test_wrong_feature_version_is_refused(tmp_path):
    rng = np.random.default_rng(0)
    rec = Recognizer(("a", "b"), np.zeros(3), np.ones(3), init_parameters(3, 2, 2, rng))
    path = tmp_path / "old.npz"
    np.savez(path, classes=np.array(rec.classes), feature_mean=rec.feature_mean, feature_std=rec.feature_std,
             feature_version=0, **rec.params.as_dict())
    with pytest.raises(ValueError, match="retrain"):
        Recognizer.load(path)


K_SMALL = CameraIntrinsics.from_fov(320, 240, math.radians(60))
DRINK, APPLE = (1.0, 0.45, 0.0), (0.8, 0.03, 0.05)


def rendered_regions(seed):
    """One view of a drink, an apple and an orange ball (same colour as the drink, not a catalog object)
    under a random light, at a random distance: their feature vectors and labels."""
    rng = np.random.default_rng(seed)
    distance = rng.uniform(0.6, 1.4)
    T = look_at((0.0, 0.0, 1.35), (distance, 0.0, 0.8))
    y0 = rng.uniform(-0.05, 0.05)
    shapes = [Cylinder((distance, y0, 0.81), 0.033, 0.12, DRINK),
              Sphere((distance, y0 + 0.13, 0.79), 0.04, APPLE),
              Sphere((distance + 0.05, y0 - 0.15, 0.80), 0.05, DRINK)]
    light = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.3, 1.0))
    tint = (1.0, rng.uniform(0.8, 1.0), rng.uniform(0.65, 1.0))  # warm to white light
    bgr, depth, labels = render(K_SMALL, T, shapes, Table((0.3, 2.0), (-0.6, 0.6), 0.75), light_direction=light,
                                light_color=tint, color_noise=0.01, rng=seed)
    hsv = bgr_to_hsv(bgr)
    cloud = organized_cloud(depth, K_SMALL)
    up = np.linalg.inv(T)[:3, :3] @ [0.0, 0.0, 1.0]
    feats = []
    for index in range(3):
        mask = labels == index
        feats.append(region_features(hsv, mask, region_points(cloud, mask, 1), up, K_SMALL.fx))
    return feats, ["drink", "apple", "none"]


def test_recognizer_tells_close_colours_and_shapes_apart_on_renders():
    train_x, train_y = [], []
    for seed in range(14):
        f, l = rendered_regions(seed)
        train_x += f
        train_y += l
    assert len(train_x[0]) == FEATURE_COUNT
    partial = dict(zip(FEATURE_NAMES, train_x[0]))
    assert partial["occluded_fraction"] == 0.0 and partial["border_cut"] == 0.0  # not measured on a bare mask
    recognizer, history = train_recognizer(np.array(train_x), train_y, hidden=16, epochs=150, seed=0)
    test_x, test_y = [], []
    for seed in range(100, 106):  # fresh views
        f, l = rendered_regions(seed)
        test_x += f
        test_y += l
    assert recognizer.accuracy(np.array(test_x), test_y) == 1.0
