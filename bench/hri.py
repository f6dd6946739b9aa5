"""Benchmark: spoken-command recognition and gesture recognition.

Speech: commands of the house's language synthesized with espeak-ng voices other than the default, at
several speeds, every third one with white noise at 15 dB SNR, decoded by the plain pocketsphinx
decoder (baseline: default settings, JSGF grammar) and by ours (two passes + grammar rescoring, see
servicebot/hri/speech_in.py). Figures: exact-intent rate and ms per utterance after the model is loaded,
on the set of seed 0 and (full run only) on the held-out sets of HELD_OUT_SEEDS, which check that a change
was not tuned to seed 0.

Gestures: every shared photo (assets/people) and landmark fixture (tests/data/hand_landmarks) against
its expected label, and ms per 640x480 frame (median and p95 wall time, median CPU time of this process,
all threads) for pose and for the hand settings in HAND_SETTINGS: the current default (still-image
mode, full model, the baseline) against the lite model, a downscaled input, and tracking (video) mode,
on one stream of the photos timed frame by frame in turn. Each setting's photo labels are checked too.
"""
from __future__ import annotations

import itertools
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VOICES = ["en-us", "en+m3", "en+f2", "en-gb", "en-gb-scotland", "en-us-nyc", "en-029", "en-gb-x-rp"]
SPEEDS = [130, 175, 220]
NOISE_SNR_DB = 15.0
#: Other seeds of the same recipe: fresh sentences and noise, so a change tuned to seed 0 shows here.
HELD_OUT_SEEDS = [1, 2, 3, 4]
PHOTO_LABELS = {"thumbs_up_hand.jpg": "thumbs_up", "two_thumbs_up.jpg": "thumbs_up",
                "person_sitting.jpg": "none", "people_walking.jpg": "none"}
FIXTURE_LABELS = {"fist.json": "fist", "pointing_up.json": "pointing", "thumb_up.json": "thumbs_up",
                  "victory.json": "victory"}


def _speech_set(language, per_pair: int, seed: int, folder: Path):
    from servicebot.hri.audio import add_noise, load_speech

    rng = np.random.default_rng(seed)
    sentences = language.canonical_sentences()
    items = []
    for (voice, speed), k in itertools.product(itertools.product(VOICES, SPEEDS), range(per_pair)):
        text = sentences[int(rng.integers(len(sentences)))]
        path = folder / f"{len(items):03d}.wav"
        subprocess.run(["espeak-ng", "-v", voice, "-s", str(speed), "-w", str(path), text], check=True)
        samples = load_speech(path)
        noisy = len(items) % 3 == 2
        if noisy:
            samples = add_noise(samples, NOISE_SNR_DB, rng)
        items.append({"text": text, "voice": voice, "speed": speed, "noisy": noisy, "samples": samples})
    return items


def _score(recognizer, language, items) -> dict:
    times, correct, by_voice, misses = [], 0, {}, []
    for item in items:
        start = time.perf_counter()
        text = recognizer.recognize(item["samples"])
        times.append(time.perf_counter() - start)
        ok = language.parse(text) == language.parse(item["text"])
        correct += ok
        hits, total = by_voice.get(item["voice"], (0, 0))
        by_voice[item["voice"]] = (hits + ok, total + 1)
        if not ok:
            misses.append(f"{item['voice']}@{item['speed']}{' noisy' if item['noisy'] else ''}: "
                          f"'{item['text']}' -> '{text}'")
    return {"exact_intent_rate": round(correct / len(items), 4), "correct": correct, "n": len(items),
            "ms_mean": round(1000 * float(np.mean(times)), 1), "ms_median": round(1000 * float(np.median(times)), 1),
            "ms_max": round(1000 * float(np.max(times)), 1),
            "by_voice": {v: f"{h}/{t}" for v, (h, t) in by_voice.items()}, "misses": misses}


def speech(quick: bool) -> dict:
    from servicebot.hri.commands import CommandLanguage
    from servicebot.hri.speech_in import PocketsphinxRecognizer
    from servicebot.house import load_house

    language = CommandLanguage.from_house(load_house())
    held_out_seeds = [] if quick else HELD_OUT_SEEDS
    with tempfile.TemporaryDirectory() as folder:
        items = _speech_set(language, 1 if quick else 3, seed=0, folder=Path(folder))
        held_out = {seed: _speech_set(language, 3, seed=seed, folder=Path(folder)) for seed in held_out_seeds}
    if quick:
        items = items[::4]
    out = {}
    for name, kwargs in (("baseline_plain_jsgf", {"tuned": False, "rescore": False}), ("ours", {})):
        start = time.perf_counter()
        recognizer = PocketsphinxRecognizer(language, **kwargs)
        load = time.perf_counter() - start
        out[name] = {"load_s": round(load, 2), **_score(recognizer, language, items)}
        if held_out:
            scores = {seed: _score(recognizer, language, set_items) for seed, set_items in held_out.items()}
            correct, n = sum(s["correct"] for s in scores.values()), sum(s["n"] for s in scores.values())
            out[name]["held_out"] = {"seeds": held_out_seeds, "exact_intent_rate": round(correct / n, 4),
                                     "correct": correct, "n": n,
                                     "per_seed": {seed: f"{s['correct']}/{s['n']}" for seed, s in scores.items()},
                                     "ms_mean": round(float(np.mean([s["ms_mean"] for s in scores.values()])), 1),
                                     "ms_max": max(s["ms_max"] for s in scores.values()),
                                     **({"misses": [m for s in scores.values() for m in s["misses"]]}
                                        if name == "ours" else {})}
    base, ours = out["baseline_plain_jsgf"], out["ours"]
    out["accuracy_gain_points"] = round(100 * (ours["exact_intent_rate"] - base["exact_intent_rate"]), 1)
    if held_out:
        out["held_out_accuracy_gain_points"] = round(
            100 * (ours["held_out"]["exact_intent_rate"] - base["held_out"]["exact_intent_rate"]), 1)
    out["median_time_ratio_ours_over_baseline"] = round(ours["ms_median"] / base["ms_median"], 2)
    return out


#: Hand settings measured against the current default (the baseline, first). ``input`` is the side the
#: 640x480 frame is shrunk to before MediaPipe sees it (the landmarks are normalized, so they map back).
HAND_SETTINGS = {
    "baseline_still_full": {"video": False, "hand_model_complexity": 1, "max_hands": 2},
    "still_lite": {"video": False, "hand_model_complexity": 0, "max_hands": 2},
    "still_full_320x240_input": {"video": False, "hand_model_complexity": 1, "max_hands": 2,
                                 "input": (320, 240)},
    "video_full_2_hands": {"video": True, "hand_model_complexity": 1, "max_hands": 2},
    "video_full_1_hand": {"video": True, "hand_model_complexity": 1, "max_hands": 1},
    "video_lite_2_hands": {"video": True, "hand_model_complexity": 0, "max_hands": 2},
    "video_full_1_hand_redetect_10": {"video": True, "hand_model_complexity": 1, "max_hands": 1,
                                      "redetect_after": 10},
    "video_lite_1_hand": {"video": True, "hand_model_complexity": 0, "max_hands": 1},
}
CLIP_FRAMES = 8  # a stream shows each photo for this many frames, then the next one


def _hand_accuracy(recognizer, setting: dict, images: dict) -> list[str]:
    """Misread photos: each once (still mode), or as a clip of CLIP_FRAMES frames with every frame judged
    (video mode)."""
    wrong = []
    for name, image in images.items():
        frames = [image] * (CLIP_FRAMES if setting["video"] else 1)
        got = [_analyze(recognizer, setting, frame).gesture for frame in frames]
        if any(g != PHOTO_LABELS[name] for g in got):
            wrong.append(f"{name}: {sorted(set(got))}")
    return wrong


def _analyze(recognizer, setting: dict, frame: np.ndarray):
    import cv2

    if "input" in setting:
        frame = cv2.resize(frame, setting["input"], interpolation=cv2.INTER_AREA)
    return recognizer.analyze(frame, pose=False)


def _stats(seconds: list[float]) -> dict:
    ms = 1000 * np.asarray(seconds)
    return {"ms_median": round(float(np.median(ms)), 1), "ms_p95": round(float(np.percentile(ms, 95)), 1)}


def gestures(quick: bool) -> dict:
    """Labels of the fixtures and photos, and ms per 640x480 frame for each hand setting (interleaved)."""
    import cv2

    from servicebot.hri.gestures import GestureRecognizer, classify_hand, load_landmarks, read_image

    wrong = []
    for name, label in FIXTURE_LABELS.items():
        points, handedness = load_landmarks(ROOT / "tests" / "data" / "hand_landmarks" / name)
        got = classify_hand(points, handedness).label
        if got != label:
            wrong.append(f"{name}: {got}")
    photos = {name: read_image(ROOT / "assets" / "people" / name) for name in PHOTO_LABELS}
    with GestureRecognizer(pose=True) as default:  # the CLI's --image settings, pose included
        for name, image in photos.items():
            if default.analyze(image).gesture != PHOTO_LABELS[name]:
                wrong.append(f"{name}: {default.analyze(image).gesture}")
        frames = [cv2.resize(image, (640, 480)) for image in photos.values()]
        for frame in frames:  # first calls are slower: not measured
            default.analyze(frame)
        pose_times = []
        for _ in range(2 if quick else 6):
            for frame in frames:
                start = time.perf_counter()
                default.pose.process(frame)
                pose_times.append(time.perf_counter() - start)
    n = len(FIXTURE_LABELS) + len(PHOTO_LABELS)
    out = {"accuracy": round((n - len(wrong)) / n, 4), "correct": n - len(wrong), "n": n, "wrong": wrong,
           "frame": "640x480", "pose_ms": _stats(pose_times)}

    # Every setting on the same frames, one frame each in turn, so a busy machine slows them alike.
    settings = {k: v for k, v in HAND_SETTINGS.items() if not quick or k in ("baseline_still_full",
                                                                             "video_full_1_hand_redetect_10")}
    recognizers = {k: GestureRecognizer(max_hands=v["max_hands"], pose=False, video=v["video"],
                                        hand_model_complexity=v["hand_model_complexity"],
                                        redetect_after=v.get("redetect_after", 0))
                   for k, v in settings.items()}
    try:
        misread = {k: _hand_accuracy(recognizers[k], v, {n: f for n, f in zip(photos, frames)})
                   for k, v in settings.items()}
        wall = {k: [] for k in settings}
        cpu = {k: [] for k in settings}
        rounds = 1 if quick else 4
        stream = [frame for _ in range(rounds) for frame in frames for _ in range(CLIP_FRAMES)]
        for frame in stream:  # a video of the photos, each shown for CLIP_FRAMES frames
            for k, v in settings.items():
                start, start_cpu = time.perf_counter(), time.process_time()
                _analyze(recognizers[k], v, frame)
                wall[k].append(time.perf_counter() - start)
                cpu[k].append(time.process_time() - start_cpu)
    finally:
        for recognizer in recognizers.values():
            recognizer.close()
    base = _stats(wall["baseline_still_full"])
    hands = {}
    for k in settings:
        stats = _stats(wall[k])
        hands[k] = {**stats, "cpu_ms_median": _stats(cpu[k])["ms_median"],
                    "median_ratio_over_baseline": round(stats["ms_median"] / base["ms_median"], 2),
                    "photos_misread": misread[k]}
    out["hands"] = hands
    out["frames_timed_per_setting"] = len(stream)
    return out


def run(quick: bool = False) -> dict:
    return {"speech": speech(quick), "gestures": gestures(quick)}


if __name__ == "__main__":
    import json
    print(json.dumps(run(), indent=1))
