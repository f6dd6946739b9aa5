"""A small neural network, written and trained here by backpropagation, that names segmented regions.

Colour thresholds alone confuse objects of close colours (the orange drink beside a red apple: under a warm
light their hues drift toward each other). The recognizer looks at more than one threshold: a *feature
vector* of the region (:func:`region_features`, shared by training and inference)

* a hue histogram of the region's pixels (``HUE_BINS`` bins over OpenCV's 0-179, summing to 1),
* the mean and spread of saturation and value,
* its size in metres from the depth (height along up, width, length along the main axis, the three PCA
  standard deviations, the visible area), its elongation, the pixel bounding-box aspect and fill ratio,
* how *partial* the view of it is (feature version 2): the fraction of the pixels just around its outline
  that are closer to the camera (something in front hides part of it) and the length of its outline cut by
  the image border relative to its size. A half-hidden orange ball or a border-cut yellow box shows a
  size and outline that a whole drink or pringles can could also show; knowing the view is partial lets
  the network weigh those cues less and stop taking such regions for targets,

and a one-hidden-layer perceptron maps it to class probabilities:

    z1 = x W1 + b1,  a1 = tanh(z1),  z2 = a1 W2 + b2,  p = softmax(z2)
    loss = -mean log p[label] + (weight_decay / 2) (|W1|^2 + |W2|^2)

Backpropagation is the chain rule applied from the loss back to each weight:

    dz2 = (p - onehot) / N,  dW2 = a1^T dz2,  db2 = sum dz2
    da1 = dz2 W2^T,  dz1 = da1 (1 - a1^2),  dW1 = x^T dz1,  db1 = sum dz1

(:func:`loss_and_gradients`; a test checks it against finite differences). Training
(:func:`train_recognizer`) standardises the features (mean and standard deviation stored with the weights),
then runs mini-batch Adam from a seeded initialisation: same data and seed, same network. Weights are saved
and loaded as ``.npz`` (:meth:`Recognizer.save`, :meth:`Recognizer.load`).

A class such as ``"none"`` for regions that are no catalog object lets the network reject false segments.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from servicebot.skills.shape_analysis import analyze_shape

HUE_BINS = 18
FEATURE_VERSION = 2
#: Names of the entries of a feature vector, in order.
FEATURE_NAMES = tuple([f"hue_{i}" for i in range(HUE_BINS)] + [
    "saturation_mean", "saturation_std", "value_mean", "value_std",
    "height_m", "width_m", "length_m", "pca_std1_m", "pca_std2_m", "pca_std3_m", "visible_area_m2",
    "elongation", "bbox_aspect", "bbox_fill", "occluded_fraction", "border_cut"])
FEATURE_COUNT = len(FEATURE_NAMES)


def region_features(hsv: np.ndarray, mask: np.ndarray, points: np.ndarray, up: np.ndarray,
                    focal_px: float, occluded_fraction: float = 0.0, border_cut: float = 0.0) -> np.ndarray:
    """The feature vector of one region: its HSV pixels under ``mask``, its 3D ``points`` (N >= 3, camera
    frame), the ``up`` direction in that frame and the camera focal length in pixels (for metric area).

    ``occluded_fraction`` (0-1) and ``border_cut`` (border pixels of the region / sqrt(its area)) say how
    much of it is hidden or cut off; :func:`~servicebot.skills.object_detection.features_of_region`
    measures them on the full frame (a crop of it cannot tell)."""
    mask = np.asarray(mask, dtype=bool)
    pixels = hsv[mask].astype(float)
    if len(pixels) == 0 or len(points) < 3:
        raise ValueError("a region needs pixels and at least 3 points for features")
    hue_hist = np.bincount((pixels[:, 0] * HUE_BINS / 180).astype(int).clip(0, HUE_BINS - 1),
                           minlength=HUE_BINS) / len(pixels)
    sat, val = pixels[:, 1] / 255, pixels[:, 2] / 255
    shape = analyze_shape(points, up)
    stds = np.sqrt(shape.variances)
    depth = np.median(points[:, 2])
    visible_area = mask.sum() * (depth / focal_px) ** 2  # each pixel covers (z / f)^2 square metres
    rows, cols = np.nonzero(mask)
    bbox_h, bbox_w = rows.max() - rows.min() + 1, cols.max() - cols.min() + 1
    return np.concatenate([hue_hist, [sat.mean(), sat.std(), val.mean(), val.std(),
                                      shape.height, shape.width, shape.length, *stds, visible_area,
                                      min(shape.elongation, 10.0), bbox_h / bbox_w, mask.sum() / (bbox_h * bbox_w),
                                      occluded_fraction, min(border_cut, 4.0)]])


@dataclass
class Parameters:
    """Weights of the one-hidden-layer network."""

    W1: np.ndarray
    b1: np.ndarray
    W2: np.ndarray
    b2: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        return {"W1": self.W1, "b1": self.b1, "W2": self.W2, "b2": self.b2}


def init_parameters(inputs: int, hidden: int, classes: int, rng: np.random.Generator) -> Parameters:
    """Glorot-uniform weights (keeps tanh out of saturation at the start), zero biases."""
    def glorot(fan_in, fan_out):
        limit = np.sqrt(6 / (fan_in + fan_out))
        return rng.uniform(-limit, limit, size=(fan_in, fan_out))
    return Parameters(glorot(inputs, hidden), np.zeros(hidden), glorot(hidden, classes), np.zeros(classes))


def softmax(logits: np.ndarray) -> np.ndarray:
    shifted = logits - logits.max(axis=1, keepdims=True)  # avoids overflow; softmax is shift-invariant
    e = np.exp(shifted)
    return e / e.sum(axis=1, keepdims=True)


def forward(params: Parameters, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hidden activations and class probabilities for standardised inputs (N, F)."""
    hidden = np.tanh(x @ params.W1 + params.b1)
    return hidden, softmax(hidden @ params.W2 + params.b2)


def loss_and_gradients(params: Parameters, x: np.ndarray, y: np.ndarray,
                       weight_decay: float = 0.0) -> tuple[float, Parameters]:
    """Cross-entropy (+ L2) loss of integer labels ``y`` and its gradient with respect to every weight."""
    n = len(x)
    hidden, probs = forward(params, x)
    loss = -np.mean(np.log(probs[np.arange(n), y] + 1e-12))
    loss += weight_decay / 2 * (np.sum(params.W1 ** 2) + np.sum(params.W2 ** 2))
    d_logits = probs.copy()
    d_logits[np.arange(n), y] -= 1
    d_logits /= n
    dW2 = hidden.T @ d_logits + weight_decay * params.W2
    db2 = d_logits.sum(axis=0)
    d_hidden = d_logits @ params.W2.T * (1 - hidden ** 2)
    dW1 = x.T @ d_hidden + weight_decay * params.W1
    db1 = d_hidden.sum(axis=0)
    return float(loss), Parameters(dW1, db1, dW2, db2)


@dataclass
class Recognizer:
    """A trained network with its class names and feature standardisation."""

    classes: tuple[str, ...]
    feature_mean: np.ndarray
    feature_std: np.ndarray
    params: Parameters
    #: The probability from which a region counts as its best class (the operating point chosen on held-out
    #: training data, when training chose one), or None.
    min_confidence: float | None = None

    def probabilities(self, features: np.ndarray) -> np.ndarray:
        """Class probabilities (N, C) of raw feature vectors (N, F) or (F,)."""
        x = (np.atleast_2d(np.asarray(features, dtype=float)) - self.feature_mean) / self.feature_std
        return forward(self.params, x)[1]

    def predict(self, features: np.ndarray) -> list[str]:
        return [self.classes[i] for i in np.argmax(self.probabilities(features), axis=1)]

    def classify(self, features: np.ndarray) -> tuple[str, float]:
        """The most probable class of one feature vector and its probability."""
        probs = self.probabilities(features)[0]
        best = int(np.argmax(probs))
        return self.classes[best], float(probs[best])

    def accuracy(self, features: np.ndarray, labels) -> float:
        return float(np.mean(np.asarray(self.predict(features)) == np.asarray(labels)))

    def save(self, path: str | Path) -> None:
        extra = {} if self.min_confidence is None else {"min_confidence": self.min_confidence}
        np.savez(path, classes=np.array(self.classes), feature_mean=self.feature_mean,
                 feature_std=self.feature_std, feature_version=FEATURE_VERSION, **extra, **self.params.as_dict())

    @classmethod
    def load(cls, path: str | Path) -> "Recognizer":
        with np.load(path, allow_pickle=False) as data:
            if int(data["feature_version"]) != FEATURE_VERSION:
                raise ValueError(f"{path}: weights made for feature version {int(data['feature_version'])}, "
                                 f"this code computes version {FEATURE_VERSION}; retrain the recognizer")
            params = Parameters(data["W1"], data["b1"], data["W2"], data["b2"])
            min_confidence = float(data["min_confidence"]) if "min_confidence" in data else None
            return cls(tuple(str(c) for c in data["classes"]), data["feature_mean"], data["feature_std"], params,
                       min_confidence)


@dataclass(frozen=True)
class TrainingHistory:
    losses: list[float]  # mean training loss per epoch
    train_accuracy: float


def train_recognizer(features: np.ndarray, labels, hidden: int = 32, epochs: int = 300, batch_size: int = 32,
                     learning_rate: float = 0.01, weight_decay: float = 1e-4,
                     seed: int | np.random.Generator = 0,
                     classes: tuple[str, ...] | None = None) -> tuple[Recognizer, TrainingHistory]:
    """Train a recognizer on (N, F) feature vectors and N string labels with mini-batch Adam.

    ``classes`` fixes the output order (default: the sorted distinct labels). Returns the network and the
    loss curve. Deterministic for a given ``seed``.
    """
    rng = np.random.default_rng(seed)
    x_raw = np.asarray(features, dtype=float)
    labels = np.asarray(labels)
    if x_raw.ndim != 2 or len(x_raw) != len(labels) or len(x_raw) == 0:
        raise ValueError(f"expected (N, F) features and N labels, got {x_raw.shape} and {labels.shape}")
    classes = tuple(sorted(set(labels.tolist()))) if classes is None else tuple(classes)
    index = {name: i for i, name in enumerate(classes)}
    y = np.array([index[str(label)] for label in labels])
    mean = x_raw.mean(axis=0)
    std = x_raw.std(axis=0)
    std = np.where(std > 1e-9, std, 1.0)  # a constant feature stays 0 after centring
    x = (x_raw - mean) / std

    params = init_parameters(x.shape[1], hidden, len(classes), rng)
    names = ("W1", "b1", "W2", "b2")
    moment1 = {k: np.zeros_like(v) for k, v in params.as_dict().items()}
    moment2 = {k: np.zeros_like(v) for k, v in params.as_dict().items()}
    beta1, beta2, eps, step = 0.9, 0.999, 1e-8, 0
    losses = []
    for _ in range(epochs):
        order = rng.permutation(len(x))
        epoch_loss = 0.0
        for start in range(0, len(x), batch_size):
            batch = order[start:start + batch_size]
            loss, grads = loss_and_gradients(params, x[batch], y[batch], weight_decay)
            epoch_loss += loss * len(batch)
            step += 1
            for name in names:  # Adam: momentum on the gradient, per-weight step from its running scale
                g = getattr(grads, name)
                moment1[name] = beta1 * moment1[name] + (1 - beta1) * g
                moment2[name] = beta2 * moment2[name] + (1 - beta2) * g ** 2
                m_hat = moment1[name] / (1 - beta1 ** step)
                v_hat = moment2[name] / (1 - beta2 ** step)
                setattr(params, name, getattr(params, name) - learning_rate * m_hat / (np.sqrt(v_hat) + eps))
        losses.append(epoch_loss / len(x))
    recognizer = Recognizer(classes, mean, std, params)
    return recognizer, TrainingHistory(losses, recognizer.accuracy(x_raw, labels))
