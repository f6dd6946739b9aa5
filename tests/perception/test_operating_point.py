"""The recognizer's operating point: read off a held-out precision/recall curve, never off the bench."""
import numpy as np

from servicebot.perception import (MIN_CONFIDENCE, choose_operating_point, held_out_probabilities,
                                   operating_confidence, operating_curve)
from servicebot.skills.recognizer import Recognizer, init_parameters

CLASSES = ("drink", "none")


def test_curve_counts_named_regions_above_each_threshold():
    # Four drink regions and two "none" regions (one of them taken for a drink with probability 0.7).
    probs = np.array([[0.99, 0.01], [0.9, 0.1], [0.65, 0.35], [0.2, 0.8], [0.7, 0.3], [0.1, 0.9]])
    labels = ["drink", "drink", "drink", "drink", "none", "none"]
    curve = {c["threshold"]: c for c in operating_curve(probs, labels, CLASSES, thresholds=[0.6, 0.75, 0.95])}
    assert curve[0.6] == {"threshold": 0.6, "precision": 3 / 4, "recall": 3 / 4, "wrong": 1, "missed": 1}
    assert curve[0.75] == {"threshold": 0.75, "precision": 1.0, "recall": 2 / 4, "wrong": 0, "missed": 2}
    assert curve[0.95]["recall"] == 1 / 4


def test_operating_point_has_the_fewest_wrong_plus_missed_regions():
    curve = [{"threshold": 0.6, "wrong": 21, "missed": 13},
             {"threshold": 0.7, "wrong": 17, "missed": 14},
             {"threshold": 0.8, "wrong": 16, "missed": 20},  # more precise, but loses more than it gains
             {"threshold": 0.9, "wrong": 13, "missed": 28}]
    assert choose_operating_point(curve)["threshold"] == 0.7
    curve[0]["missed"] = 10  # a tie at 31 errors: the lower threshold keeps more recall
    assert choose_operating_point(curve)["threshold"] == 0.6


def test_held_out_probabilities_come_from_networks_that_did_not_see_the_view():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(120, 2))
    labels = np.where(x[:, 0] > 0, "drink", "none")
    views = np.arange(120) // 3
    labels[views == 7] = np.where(labels[views == 7] == "drink", "none", "drink")  # one view labelled wrong
    probs = held_out_probabilities(x, list(labels), views, CLASSES, folds=4, hidden=4, epochs=40)
    named = np.array(CLASSES)[np.argmax(probs, axis=1)]
    # Its own labels never trained the network that scores it: it disagrees with them.
    assert np.all(named[views == 7] != labels[views == 7])
    assert np.mean(named[views != 7] == labels[views != 7]) > 0.9


def test_operating_confidence_comes_from_the_weights_when_they_carry_one():
    rec = Recognizer(CLASSES, np.zeros(2), np.ones(2), init_parameters(2, 2, 2, np.random.default_rng(0)))
    assert operating_confidence(rec) == operating_confidence(None) == MIN_CONFIDENCE
    rec.min_confidence = 0.8
    assert operating_confidence(rec) == 0.8
