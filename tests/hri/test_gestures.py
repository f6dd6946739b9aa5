"""Gesture labels for the shared photos and landmark fixtures, and for rotated/mirrored/scaled variants."""
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from servicebot.errors import UserError
from servicebot.hri.gestures import (GestureRecognizer, classify_hand, classify_pose, image_direction,
                                     load_landmarks, read_image, video_frames)

ROOT = Path(__file__).resolve().parents[2]
PHOTOS = ROOT / "assets" / "people"
FIXTURES = ROOT / "tests" / "data" / "hand_landmarks"

PHOTO_LABELS = {"thumbs_up_hand.jpg": ("thumbs_up", 0), "two_thumbs_up.jpg": ("thumbs_up", 0),
                "person_sitting.jpg": ("none", 1), "people_walking.jpg": ("none", 1)}
FIXTURE_LABELS = {"fist.json": "fist", "pointing_up.json": "pointing", "thumb_up.json": "thumbs_up",
                  "victory.json": "victory"}


@pytest.fixture(scope="module")
def recognizer():
    with GestureRecognizer() as r:
        yield r


def _transform(points, angle_deg=0.0, mirror=False, scale=1.0):
    """Rotate (counter-clockwise as seen in the image), mirror and scale landmarks about their centre."""
    p = np.array(points, dtype=float)
    centre = p[:, :2].mean(axis=0)
    xy = p[:, :2] - centre
    if mirror:
        xy[:, 0] = -xy[:, 0]
    a = np.radians(angle_deg)
    rotation = np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])  # y points down
    p[:, :2] = (xy @ rotation.T) * scale + centre
    p[:, 2] *= scale
    return p


@pytest.mark.parametrize("name", sorted(FIXTURE_LABELS))
def test_fixture_labels(name):
    points, handedness = load_landmarks(FIXTURES / name)
    assert classify_hand(points, handedness).label == FIXTURE_LABELS[name]


@pytest.mark.parametrize("name", sorted(FIXTURE_LABELS))
@pytest.mark.parametrize("angle, mirror, scale", [(20, False, 1.0), (-25, False, 1.0), (0, True, 1.0),
                                                  (15, True, 0.5), (0, False, 3.0)])
def test_fixture_labels_survive_small_turns_mirroring_and_scaling(name, angle, mirror, scale):
    points, _ = load_landmarks(FIXTURES / name)
    assert classify_hand(_transform(points, angle, mirror, scale)).label == FIXTURE_LABELS[name]


def test_turning_the_hand_changes_what_direction_means():
    thumb, _ = load_landmarks(FIXTURES / "thumb_up.json")
    assert classify_hand(_transform(thumb, 180)).label == "thumbs_down"
    assert classify_hand(_transform(thumb, -110)).label == "none"  # the thumb points sideways (12 deg)
    pointing, _ = load_landmarks(FIXTURES / "pointing_up.json")
    assert classify_hand(pointing).direction == "up"
    assert classify_hand(_transform(pointing, 90)).direction == "left"
    assert classify_hand(_transform(pointing, -90)).direction == "right"
    assert classify_hand(_transform(pointing, 180)).direction == "down"
    assert image_direction(np.array([0.0, -1.0])) == ("up", 90.0)


def test_open_palm_only_when_held_up():
    # A synthetic flat hand: fingers straight and spread, wrist at the bottom.
    wrist = np.array([0.0, 0.0, 0.0])
    points = [wrist]
    for dx, dy in [(-0.6, -0.3), (-0.9, -0.5), (-1.2, -0.7), (-1.5, -0.9)]:  # thumb out to the side
        points.append(np.array([dx, dy, 0.0]))
    for x in (-0.3, -0.1, 0.1, 0.3):
        for y in (-1.0, -1.4, -1.7, -2.0):
            points.append(np.array([x * (1 + 0.1 * -y), y, 0.0]))
    hand = np.array(points)
    assert classify_hand(hand).label == "open_palm"
    assert classify_hand(_transform(hand, 30)).label == "open_palm"
    assert classify_hand(_transform(hand, 180)).label == "none"  # hanging down: not a gesture


def test_pose_hand_raised_and_pointing_arm():
    body = np.zeros((33, 3))
    body[11], body[12] = [300, 200, 0], [200, 200, 0]  # the person's left shoulder is on image right
    body[13], body[15] = [310, 300, 0], [315, 400, 0]  # left arm hanging
    body[14], body[16] = [130, 230, 0], [140, 120, 0]  # right hand up above the shoulder, elbow bent
    result = classify_pose(body)
    assert result.hands_raised == ["right"] and result.pointing is None
    body[13], body[15] = [400, 205, 0], [500, 210, 0]  # left arm straight out to image right
    result = classify_pose(body)
    assert result.pointing == "right"
    hidden = np.ones(33)
    hidden[16] = 0.1
    assert classify_pose(body, hidden).hands_raised == []


@pytest.mark.parametrize("name", sorted(PHOTO_LABELS))
def test_photo_labels(recognizer, name):
    gesture, persons = PHOTO_LABELS[name]
    result = recognizer.analyze_file(PHOTOS / name)
    assert result.gesture == gesture
    assert result.persons == persons
    assert len(result.hands) >= 1


def _variants(image):
    h, w = image.shape[:2]
    for angle in (12, -12):
        matrix = cv2.getRotationMatrix2D((w / 2, h / 2), angle, 1.0)
        yield f"rotated {angle}", cv2.warpAffine(image, matrix, (w, h), borderMode=cv2.BORDER_REFLECT)
    yield "mirrored", np.ascontiguousarray(image[:, ::-1])
    yield "scaled 0.6", cv2.resize(image, None, fx=0.6, fy=0.6, interpolation=cv2.INTER_AREA)
    yield "darker", (image * 0.55).astype(np.uint8)
    yield "brighter", np.clip(image.astype(float) * 1.35 + 10, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("name", sorted(PHOTO_LABELS))
def test_photo_variants_keep_their_label(recognizer, name):
    image = read_image(PHOTOS / name)
    for variant, changed in _variants(image):
        assert recognizer.analyze(changed).gesture == PHOTO_LABELS[name][0], variant


def test_upside_down_thumbs_up_is_thumbs_down(recognizer):
    image = read_image(PHOTOS / "thumbs_up_hand.jpg")
    assert recognizer.analyze(np.ascontiguousarray(image[::-1, ::-1])).gesture == "thumbs_down"


def test_video_file_frames(tmp_path):
    image = cv2.resize(cv2.imread(str(PHOTOS / "thumbs_up_hand.jpg")), (640, 480))
    path = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (640, 480))
    for _ in range(4):
        writer.write(image)
    writer.release()
    frames = list(video_frames(path))
    assert len(frames) == 4 and frames[0].shape == (480, 640, 3)
    with GestureRecognizer(video=True, pose=False) as tracker:
        assert [tracker.analyze(f).gesture for f in frames] == ["thumbs_up"] * 4


def test_bad_inputs_give_one_clear_error(tmp_path):
    text = tmp_path / "notes.jpg"
    text.write_text("not an image")
    with pytest.raises(UserError, match="not an image"):
        read_image(text)
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    with pytest.raises(UserError, match="empty"):
        read_image(empty)
    with pytest.raises(UserError, match="no such image"):
        read_image(tmp_path / "missing.png")
    with pytest.raises(UserError, match="not a video"):
        list(video_frames(text))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"handedness": "Left", "landmarks": [[0, 0, 0]] * 5}))
    with pytest.raises(UserError, match="21 points"):
        load_landmarks(bad)


def test_cli_gesture_json(capsys):
    from servicebot.cli import main
    files = [str(FIXTURES / n) for n in sorted(FIXTURE_LABELS)]
    assert main(["gesture", "--landmarks", *files, "--json"]) == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [(r["file"], r["gesture"], r["hands"], r["persons"]) for r in lines] == [
        (f, FIXTURE_LABELS[Path(f).name], 1, 0) for f in files]
    assert main(["gesture", "--image", str(PHOTOS / "person_sitting.jpg"), "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert (record["gesture"], record["persons"]) == ("none", 1)
    assert main(["gesture", "--image", str(ROOT / "pyproject.toml")]) == 2
    assert "not an image" in capsys.readouterr().err


def _shifted(points, dy):
    p = np.array(points, dtype=float)
    p[:, 1] += dy
    return p


def test_hands_cut_by_the_border_count_less():
    from servicebot.hri.gestures import BORDER_SCORE_FACTOR, discount_border, main_gesture

    thumb, _ = load_landmarks(FIXTURES / "thumb_up.json")  # normalized image coordinates
    whole = classify_hand(thumb, score=0.9)
    assert discount_border(whole, thumb) == whole  # well inside the picture: unchanged
    top = float(thumb[:, 1].min())  # the thumb tip is the highest point
    assert int(np.argmin(thumb[:, 1])) == 4
    near = _shifted(thumb, 0.01 - top)  # the thumb tip 1 % below the top border
    touching = discount_border(classify_hand(near, score=0.9), near)
    assert touching.label == "thumbs_up" and touching.touches_border
    assert touching.score == pytest.approx(0.9 * BORDER_SCORE_FACTOR)
    cut = _shifted(thumb, -0.05 - top)  # the thumb tip beyond the border: its position is a guess
    hand = discount_border(classify_hand(cut, score=0.9), cut)
    assert classify_hand(cut).label == "thumbs_up" and hand.label == "none" and hand.touches_border
    # A whole hand in the same frame wins over one touching the border, whatever their raw scores.
    fist, _ = load_landmarks(FIXTURES / "fist.json")
    assert main_gesture([touching, discount_border(classify_hand(fist, score=0.6), fist)]) == "fist"
    # Only the wrist at the border (a forearm entering the picture) is no cut.
    wrist_low = _shifted(thumb, 1.0 - float(thumb[0, 1]) + 0.02)
    wrist_low[1:, 1] = np.minimum(wrist_low[1:, 1], 0.9)
    assert not discount_border(classify_hand(wrist_low), wrist_low).touches_border


def test_photo_with_the_thumb_cut_by_the_border_is_no_gesture(recognizer):
    image = read_image(PHOTOS / "thumbs_up_hand.jpg")
    cut = np.ascontiguousarray(image[250:])  # the thumb leaves through the top border
    result = recognizer.analyze(cut)
    assert len(result.hands) == 1 and result.hands[0].touches_border
    assert result.gesture == "none"  # the whole model reads it as a fist


def test_tracking_one_hand_follows_a_stream_and_redetects():
    thumbs = cv2.resize(read_image(PHOTOS / "thumbs_up_hand.jpg"), (640, 480))
    sitting = cv2.resize(read_image(PHOTOS / "person_sitting.jpg"), (640, 480))
    with GestureRecognizer(max_hands=1, pose=False, video=True, redetect_after=3) as tracker:
        resets = []
        restart = tracker.hands.reset
        tracker.hands.reset = lambda: (resets.append(len(got)), restart())
        got = []
        for frame in [sitting] * 4 + [thumbs] * 4 + [sitting] * 2:
            got.append(tracker.analyze(frame).gesture)
        # A new scene loses the tracked hand for one frame; the palm detector finds the next one.
        assert got[:4] == ["none"] * 4 and got[5:8] == ["thumbs_up"] * 3 and got[8:] == ["none"] * 2
        assert resets == [2]  # the third idle tracked frame (index 2) restarted the tracker


def test_only_the_bundled_hand_models_are_accepted():
    with pytest.raises(ValueError, match="bundled"):
        GestureRecognizer(hand_model_complexity=2, pose=False)
