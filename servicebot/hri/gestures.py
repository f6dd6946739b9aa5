"""Gestures: MediaPipe's hand and pose landmarks -> thumbs up/down, open palm, fist, pointing, victory.

MediaPipe (0.10.21, ``mp.solutions``; it ships its models, so nothing is downloaded) finds up to two
hands, each as 21 landmarks in the hand model's order (0 wrist; 1-4 thumb CMC, MCP, IP, tip; 5-8 index
MCP, PIP, DIP, tip; 9-12 middle; 13-16 ring; 17-20 pinky), and one person's body as 33 pose landmarks.
The classification below is plain geometry on those points, so it can be checked on landmark files
without any model:

* A finger is *extended* when it is nearly straight - the bends at its three joints add up to less
  than 60 degrees - and its tip is farther from the wrist than its middle joint; *curled* when the
  bends add up to more than 100 degrees or the tip is nearer the wrist than the middle joint (a finger
  in between is neither, which makes the hand "none" rather than a guess). Angles do not change when
  the hand turns, moves or is scaled, and mirroring keeps them, so the finger states are invariant to
  that; only the labels that mean a direction (thumbs up/down, a palm held up) look at the image axes.
* The thumb is extended when its two last joints are nearly straight and its tip stands away from
  the index knuckle (more than 0.6 palm lengths, the palm being wrist to middle knuckle).
* Labels: four fingers extended on a hand held up (wrist to middle knuckle within 60 degrees of image
  up; a hand hanging by the side or resting on a knee is not a gesture) -> ``open_palm``; index and middle only -> ``victory``; index only ->
  ``pointing`` (with its direction in the image, from the index knuckle to the tip); four fingers
  curled with the thumb extended -> ``thumbs_up`` / ``thumbs_down`` when the thumb points within 60
  degrees of image up / down (a sideways thumb is ``none``); four fingers curled and the thumb folded
  -> ``fist``; anything else -> ``none``.

A hand cut by the image border counts less. MediaPipe still places all 21 landmarks when part of the
hand is outside the picture (normalized coordinates below 0 or above 1), but those points are guesses:
in the simulator a photo whose thumb was cut off by the camera's border read as thumbs down. So a hand
whose thumb or finger joints (landmarks 2-20; the wrist and thumb base may leave the picture, a forearm
usually does) lie outside the image shows ``none``, and a hand with any of landmarks 1-20 within
``BORDER_MARGIN`` of the border keeps its label at ``BORDER_SCORE_FACTOR`` of its score, so that a
whole hand in the same frame wins (see :func:`discount_border`).

From the pose: ``persons`` (MediaPipe's legacy pose model finds at most one person per image), which
hands are raised (wrist above its shoulder in the image) and an arm pointing sideways (elbow nearly
straight, the arm more than 45 degrees away from hanging down).

Inputs: image files, video files, a webcam and numpy RGB frames (the robot's head camera).
"""
from __future__ import annotations

import contextlib
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import numpy as np

from servicebot.errors import UserError
from servicebot.quiet import quiet_c_output

GESTURES = ("thumbs_up", "thumbs_down", "open_palm", "fist", "pointing", "victory", "none")
WRIST = 0
THUMB = (1, 2, 3, 4)
FINGERS = {"index": (5, 6, 7, 8), "middle": (9, 10, 11, 12), "ring": (13, 14, 15, 16), "pinky": (17, 18, 19, 20)}
EXTENDED_MAX_BEND = 60.0  # degrees, summed over a finger's three joints
CURLED_MIN_BEND = 100.0
THUMB_MAX_BEND = 50.0  # summed over the thumb's MCP and IP joints
THUMB_MIN_REACH = 0.6  # thumb tip to index knuckle, in palm lengths
THUMB_VERTICAL_TOLERANCE = 60.0  # degrees from straight up / down
OPEN_PALM_TOLERANCE = 60.0  # degrees the held-up hand may lean from straight up

BORDER_MARGIN = 0.03  # of the image width / height: a landmark this near the border may be cut
BORDER_SCORE_FACTOR = 0.5  # a hand touching the border counts half against a whole one
GUESSED_WHEN_CUT = tuple(range(2, 21))  # landmarks a label rests on (not the wrist or the thumb base)

MEDIAPIPE_FIX = ("reinstall it with the set-up script: rm .venv/.servicebot-installed && bin/servicebot "
                 "(it installs mediapipe==0.10.21 with --no-deps and its run-time needs)")


# --- geometry on landmarks ---------------------------------------------------------------------

def _bend(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """How much the chain a -> b -> c turns at b, in degrees (0 = straight)."""
    u, v = b - a, c - b
    norm = float(np.linalg.norm(u) * np.linalg.norm(v))
    if norm == 0.0:
        return 0.0
    return math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(u, v)) / norm))))


def image_direction(vector: np.ndarray) -> tuple[str, float]:
    """A 2-D image vector (x right, y down) as "up" / "down" / "left" / "right" and its angle.

    The angle is in degrees counter-clockwise from image right, as a person looking at the picture
    sees it (so "up" is 90).
    """
    angle = math.degrees(math.atan2(-float(vector[1]), float(vector[0])))
    names = ["right", "up", "left", "down"]
    return names[int(((angle + 45.0) % 360.0) // 90.0)], angle


@dataclass
class FingerStates:
    """Per finger: True extended, False curled, None in between; plus the thumb."""

    thumb: bool
    fingers: dict[str, bool | None]
    thumb_angle: float  # image angle of the thumb (MCP -> tip), degrees CCW from right


def finger_states(points: np.ndarray) -> FingerStates:
    """Which fingers are extended or curled, from 21 landmarks (x right, y down, any common scale)."""
    p = np.asarray(points, dtype=float)
    wrist = p[WRIST]
    fingers: dict[str, bool | None] = {}
    for name, (mcp, pip, dip, tip) in FINGERS.items():
        bend = _bend(wrist, p[mcp], p[pip]) + _bend(p[mcp], p[pip], p[dip]) + _bend(p[pip], p[dip], p[tip])
        reaches = np.linalg.norm(p[tip] - wrist) > np.linalg.norm(p[pip] - wrist)
        if bend < EXTENDED_MAX_BEND and reaches:
            fingers[name] = True
        elif bend > CURLED_MIN_BEND or not reaches:
            fingers[name] = False
        else:
            fingers[name] = None
    palm = float(np.linalg.norm(p[9] - wrist)) or 1e-9
    cmc, mcp, ip, tip = (p[i] for i in THUMB)
    thumb_bend = _bend(mcp, ip, tip) + _bend(cmc, mcp, ip)
    reach = float(np.linalg.norm(tip - p[5])) / palm
    thumb = thumb_bend < THUMB_MAX_BEND and reach > THUMB_MIN_REACH
    _, thumb_angle = image_direction((tip - mcp)[:2])
    return FingerStates(thumb, fingers, thumb_angle)


@dataclass
class HandGesture:
    """One hand's label; ``direction``/``angle`` for pointing (and the thumb's for thumbs up/down)."""

    label: str
    direction: str | None = None
    angle: float | None = None
    handedness: str | None = None
    score: float = 1.0
    touches_border: bool = False  # some landmarks are at or beyond the image border (see discount_border)

    def as_dict(self) -> dict:
        return {"gesture": self.label, "direction": self.direction,
                "angle": None if self.angle is None else round(self.angle, 1), "handedness": self.handedness,
                "touches_border": self.touches_border}


def classify_hand(points: np.ndarray, handedness: str | None = None, score: float = 1.0) -> HandGesture:
    """The gesture of one hand from its 21 landmarks (see the module docstring for the rules)."""
    p = np.asarray(points, dtype=float)
    if p.shape != (21, 3) and p.shape != (21, 2):
        raise ValueError(f"expected 21 hand landmarks of [x, y, z], got shape {p.shape}")
    if p.shape[1] == 2:
        p = np.hstack([p, np.zeros((21, 1))])
    states = finger_states(p)
    f = states.fingers
    up = [f["index"], f["middle"], f["ring"], f["pinky"]]
    if all(s is True for s in up):
        # A hand hanging by the side or resting on a knee has straight fingers too: only a hand held
        # up (wrist -> middle knuckle within OPEN_PALM_TOLERANCE of image up) is showing its palm.
        palm_direction, palm_angle = image_direction((p[9] - p[WRIST])[:2])
        if abs(palm_angle - 90.0) <= OPEN_PALM_TOLERANCE:
            return HandGesture("open_palm", "up", palm_angle, handedness, score)
        return HandGesture("none", handedness=handedness, score=score)
    if f["index"] is True and f["middle"] is True and f["ring"] is False and f["pinky"] is False:
        return HandGesture("victory", handedness=handedness, score=score)
    if f["index"] is True and f["middle"] is False and f["ring"] is False and f["pinky"] is False:
        direction, angle = image_direction((p[8] - p[5])[:2])
        return HandGesture("pointing", direction, angle, handedness, score)
    if all(s is False for s in up):
        if states.thumb:
            off_up = abs((states.thumb_angle - 90.0 + 180.0) % 360.0 - 180.0)
            off_down = abs((states.thumb_angle + 90.0 + 180.0) % 360.0 - 180.0)
            if off_up <= THUMB_VERTICAL_TOLERANCE:
                return HandGesture("thumbs_up", "up", states.thumb_angle, handedness, score)
            if off_down <= THUMB_VERTICAL_TOLERANCE:
                return HandGesture("thumbs_down", "down", states.thumb_angle, handedness, score)
            return HandGesture("none", handedness=handedness, score=score)
        return HandGesture("fist", handedness=handedness, score=score)
    return HandGesture("none", handedness=handedness, score=score)


def discount_border(hand: HandGesture, normalized: np.ndarray, margin: float = BORDER_MARGIN) -> HandGesture:
    """A hand's gesture with the image border taken into account.

    ``normalized``: the hand's 21 landmarks as MediaPipe gives them, x and y in [0, 1] inside the image.

    Landmarks 2-20 outside the image: the label rests on guessed points, so it becomes ``none``.
    Landmarks 1-20 within ``margin`` of the border: the label stays, its score drops to
    ``BORDER_SCORE_FACTOR`` of itself, so :func:`main_gesture` prefers a whole hand.
    """
    xy = np.asarray(normalized, dtype=float)[:, :2]
    outside = (xy < 0.0) | (xy > 1.0)
    near = (xy < margin) | (xy > 1.0 - margin)
    if not near[1:].any():
        return hand
    if outside[list(GUESSED_WHEN_CUT)].any():
        return HandGesture("none", handedness=hand.handedness, score=hand.score * BORDER_SCORE_FACTOR,
                           touches_border=True)
    return HandGesture(hand.label, hand.direction, hand.angle, hand.handedness,
                       hand.score * BORDER_SCORE_FACTOR, touches_border=True)


def load_landmarks(path: str | Path) -> tuple[np.ndarray, str | None]:
    """A landmarks JSON file ``{"handedness": ..., "landmarks": 21 x [x, y, z]}`` -> (points, handedness)."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such landmarks file; give a JSON file with 21 [x, y, z] landmarks")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        points = np.asarray(data["landmarks"], dtype=float)
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError, ValueError) as error:
        raise UserError(f"{path}: not a landmarks file ({type(error).__name__}: {error}); expected JSON "
                        '{"handedness": "Left"|"Right", "landmarks": [[x, y, z] x 21]}') from None
    if points.shape not in ((21, 3), (21, 2)):
        raise UserError(f"{path}: landmarks: expected 21 points of [x, y, z], got shape {list(points.shape)}")
    return points, data.get("handedness")


# --- pose --------------------------------------------------------------------------------------

POSE_SHOULDER = {"left": 11, "right": 12}
POSE_ELBOW = {"left": 13, "right": 14}
POSE_WRIST = {"left": 15, "right": 16}
MIN_VISIBILITY = 0.5
STRAIGHT_ARM_MAX_BEND = 35.0  # degrees at the elbow
POINTING_MIN_LIFT = 45.0  # degrees away from hanging straight down


@dataclass
class PoseGesture:
    """What the body shows: which hands are raised, and where an arm points (image direction)."""

    hands_raised: list[str] = field(default_factory=list)  # "left" / "right": the person's own sides
    pointing: str | None = None  # "left" / "right" / "up" in the image
    pointing_angle: float | None = None


def classify_pose(points: np.ndarray, visibility: np.ndarray | None = None) -> PoseGesture:
    """Raised hands and a pointing arm from 33 pose landmarks (x right, y down, pixels)."""
    p = np.asarray(points, dtype=float)[:, :2]
    seen = np.ones(len(p), bool) if visibility is None else np.asarray(visibility) >= MIN_VISIBILITY
    result = PoseGesture()
    best_lift = 0.0
    for side in ("left", "right"):
        s, e, w = POSE_SHOULDER[side], POSE_ELBOW[side], POSE_WRIST[side]
        if not (seen[s] and seen[w]):
            continue
        if p[w, 1] < p[s, 1]:
            result.hands_raised.append(side)
        if not seen[e]:
            continue
        arm = p[w] - p[s]
        lift = math.degrees(math.atan2(abs(arm[0]), arm[1]))  # 0 = hanging down, 90 = sideways
        if _bend(p[s], p[e], p[w]) < STRAIGHT_ARM_MAX_BEND and lift > POINTING_MIN_LIFT and lift > best_lift:
            best_lift = lift
            result.pointing, result.pointing_angle = image_direction(arm)
    return result


# --- MediaPipe ---------------------------------------------------------------------------------

def load_mediapipe():
    """``mediapipe.solutions`` with its bundled hand and pose models, or one clear UserError."""
    os.environ.setdefault("GLOG_minloglevel", "2")  # MediaPipe's C++ start-up chatter
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "2")
    try:
        import mediapipe as mp
        solutions = mp.solutions
        solutions.hands.Hands, solutions.pose.Pose  # noqa: B018 - fail here if a part is missing
    except Exception as error:  # noqa: BLE001 - ImportError, AttributeError, OSError from a bad install
        raise UserError(f"mediapipe is missing or broken ({type(error).__name__}: {error}); {MEDIAPIPE_FIX}") \
            from None
    return solutions


@dataclass
class GestureResult:
    """Everything seen in one frame."""

    gesture: str
    hands: list[HandGesture]
    persons: int
    pose: PoseGesture | None = None
    seconds: float = 0.0

    def as_json(self, source: str) -> dict:
        main = next((h for h in self.hands if h.label == self.gesture), None)
        return {"file": source, "gesture": self.gesture, "hands": len(self.hands), "persons": self.persons,
                "direction": main.direction if main else None,
                "hand_raised": self.pose.hands_raised if self.pose else [],
                "arm_pointing": self.pose.pointing if self.pose else None}


def main_gesture(hands: list[HandGesture]) -> str:
    """The frame's gesture: the most confident hand that shows one, else "none"."""
    shown = [h for h in hands if h.label != "none"]
    return max(shown, key=lambda h: h.score).label if shown else "none"


class GestureRecognizer:
    """MediaPipe hands (+ pose) on RGB frames; make one and reuse it for every frame (loading takes ~1 s).

    ``video=True`` is for a stream of frames from one camera (a video file, a webcam, the robot's head
    camera): MediaPipe then follows each hand from the previous frame's landmarks, and runs its palm
    detector only while it tracks fewer than ``max_hands`` hands. With ``max_hands=2`` and one hand in
    view that is still every frame (0.9x the still-image time in bench/hri.py); with ``max_hands=1`` the
    detector is skipped on every frame that follows a found hand (0.45x). Do not use it for unrelated
    still images. One tracked hand could be a hand resting in view while the other one gestures:
    ``redetect_after`` frames in a row of tracked hands showing no gesture restart the tracker, so the
    palm detector looks at the whole frame again (0: never; the detector may pick the same hand).

    ``hand_model_complexity`` 1 is MediaPipe's full hand model, 0 its lite one (both bundled; lite takes
    about 0.7x the time but misread a rotated photo in tests/hri, so still images keep the full one).
    ``pose=False`` skips the pose model (and so ``persons``), which is slower than the hands;
    :meth:`analyze` can also skip it per frame.
    """

    def __init__(self, max_hands: int = 2, pose: bool = True, video: bool = False,
                 min_detection_confidence: float = 0.5, hand_model_complexity: int = 1,
                 redetect_after: int = 0):
        if hand_model_complexity not in (0, 1):
            raise ValueError("hand_model_complexity: 0 (lite) or 1 (full) are bundled with MediaPipe")
        solutions = load_mediapipe()
        # MediaPipe's C++ side logs its start-up and first inference (TFLite delegate, feedback tensors)
        # straight to fd 2, whatever GLOG_minloglevel says: silenced then, as a user has no use for it.
        with quiet_c_output():
            self.hands = solutions.hands.Hands(static_image_mode=not video, max_num_hands=max_hands,
                                               model_complexity=hand_model_complexity,
                                               min_detection_confidence=min_detection_confidence)
            # model_complexity 1 is the pose model MediaPipe bundles; 0 and 2 would be downloaded.
            self.pose = solutions.pose.Pose(static_image_mode=not video, model_complexity=1) if pose else None
        self._first_hands = self._first_pose = True
        self.max_hands = max_hands
        self.redetect_after = redetect_after if video else 0
        self._idle_tracked = 0  # frames in a row with max_hands tracked hands and no gesture

    def close(self) -> None:
        self.hands.close()
        if self.pose is not None:
            self.pose.close()

    def __enter__(self) -> "GestureRecognizer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def analyze(self, rgb: np.ndarray, pose: bool = True) -> GestureResult:
        """One RGB uint8 frame (H, W, 3) -> its gestures and persons (``pose=False``: hands only)."""
        frame = np.ascontiguousarray(rgb[..., :3], dtype=np.uint8)
        height, width = frame.shape[:2]
        scale = np.array([width, height, width], dtype=float)  # normalized -> pixels, z like x
        start = time.perf_counter()
        with quiet_c_output() if self._first_hands else contextlib.nullcontext():
            found = self.hands.process(frame)
        self._first_hands = False
        hands = []
        for landmarks, handed in zip(found.multi_hand_landmarks or [], found.multi_handedness or []):
            normalized = np.array([[q.x, q.y, q.z] for q in landmarks.landmark])
            label = handed.classification[0]
            hand = classify_hand(normalized * scale, label.label, float(label.score))
            hands.append(discount_border(hand, normalized))
        if self.redetect_after:
            idle = len(hands) >= self.max_hands and main_gesture(hands) == "none"
            self._idle_tracked = self._idle_tracked + 1 if idle else 0
            if self._idle_tracked >= self.redetect_after:
                self.hands.reset()  # the next frame runs the palm detector on the whole frame
                self._first_hands = True  # ... and MediaPipe logs its graph's start again
                self._idle_tracked = 0
        persons, body_gesture = 0, None
        if self.pose is not None and pose:
            with quiet_c_output() if self._first_pose else contextlib.nullcontext():
                body = self.pose.process(frame)
            self._first_pose = False
            if body.pose_landmarks is not None:
                persons = 1
                marks = body.pose_landmarks.landmark
                points = np.array([[q.x, q.y, q.z] for q in marks]) * scale
                body_gesture = classify_pose(points, np.array([q.visibility for q in marks]))
        return GestureResult(main_gesture(hands), hands, persons, body_gesture, time.perf_counter() - start)

    def analyze_file(self, path: str | Path) -> GestureResult:
        return self.analyze(read_image(path))


def read_image(path: str | Path) -> np.ndarray:
    """An image file as RGB uint8, or one clear UserError (missing, empty, not an image)."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such image file")
    if path.stat().st_size == 0:
        raise UserError(f"{path}: the file is empty; give a JPEG or PNG image")
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise UserError(f"{path}: not an image OpenCV can read; give a JPEG or PNG file")
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def video_frames(source: str | Path | int, max_frames: int | None = None) -> Iterator[np.ndarray]:
    """RGB frames of a video file or a camera index, or one clear UserError when it cannot be opened."""
    import cv2

    if not isinstance(source, int):
        path = Path(source)
        if not path.is_file():
            raise UserError(f"{path}: no such video file")
        capture = cv2.VideoCapture(str(path))
        what = f"{path}: not a video OpenCV can read; give an MP4/AVI file"
    else:
        capture = cv2.VideoCapture(source)
        what = f"camera {source}: no webcam could be opened; connect one or use --image / --video"
    if not capture.isOpened():
        raise UserError(what)
    count = 0
    try:
        while max_frames is None or count < max_frames:
            ok, frame = capture.read()
            if not ok:
                break
            count += 1
            yield cv2.cvtColor(frame, cv2.COLOR_BGR2RGB)
    finally:
        capture.release()
    if count == 0:
        raise UserError(what)
