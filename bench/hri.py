"""Benchmark: spoken-command recognition and gesture recognition.

Speech: commands of the house's language synthesized with espeak-ng voices other than the default, at
several speeds, every third one with white noise at 15 dB SNR, decoded by the plain pocketsphinx
decoder (baseline: default settings, JSGF grammar) and by ours (two passes + grammar rescoring, see
servicebot/hri/speech_in.py). Figures: exact-intent rate and ms per utterance after the model is loaded.

Gestures: every shared photo (assets/people) and landmark fixture (tests/data/hand_landmarks) against
its expected label, and ms per 640x480 frame for hands (still-image mode), hands (video mode) and pose.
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
    with tempfile.TemporaryDirectory() as folder:
        items = _speech_set(language, 1 if quick else 3, seed=0, folder=Path(folder))
    if quick:
        items = items[::4]
    out = {}
    for name, kwargs in (("baseline_plain_jsgf", {"tuned": False, "rescore": False}), ("ours", {})):
        start = time.perf_counter()
        recognizer = PocketsphinxRecognizer(language, **kwargs)
        load = time.perf_counter() - start
        out[name] = {"load_s": round(load, 2), **_score(recognizer, language, items)}
    base, ours = out["baseline_plain_jsgf"], out["ours"]
    out["accuracy_gain_points"] = round(100 * (ours["exact_intent_rate"] - base["exact_intent_rate"]), 1)
    out["median_time_ratio_ours_over_baseline"] = round(ours["ms_median"] / base["ms_median"], 2)
    return out


def gestures(quick: bool) -> dict:
    import cv2

    from servicebot.hri.gestures import GestureRecognizer, classify_hand, load_landmarks, read_image

    correct, total, wrong = 0, 0, []
    for name, label in FIXTURE_LABELS.items():
        points, handedness = load_landmarks(ROOT / "tests" / "data" / "hand_landmarks" / name)
        got = classify_hand(points, handedness).label
        correct, total = correct + (got == label), total + 1
        if got != label:
            wrong.append(f"{name}: {got}")
    frames = {name: cv2.resize(read_image(ROOT / "assets" / "people" / name), (640, 480))
              for name in PHOTO_LABELS}
    repeats = 2 if quick else 10
    timings = {}
    with GestureRecognizer(pose=True) as still:
        for name, label in PHOTO_LABELS.items():
            got = still.analyze_file(ROOT / "assets" / "people" / name).gesture
            correct, total = correct + (got == label), total + 1
            if got != label:
                wrong.append(f"{name}: {got}")
        for frame in frames.values():  # first calls are slower: not measured
            still.analyze(frame)
        for part, model in (("hands_still_ms", still.hands), ("pose_ms", still.pose)):
            times = []
            for _ in range(repeats):
                for frame in frames.values():
                    start = time.perf_counter()
                    model.process(frame)
                    times.append(time.perf_counter() - start)
            timings[part] = round(1000 * float(np.median(times)), 1)
    with GestureRecognizer(pose=False, video=True) as tracker:
        frame = frames["thumbs_up_hand.jpg"]
        tracker.analyze(frame)
        times = []
        for _ in range(repeats * 4):
            start = time.perf_counter()
            tracker.analyze(frame)
            times.append(time.perf_counter() - start)
        timings["hands_video_ms"] = round(1000 * float(np.median(times)), 1)
    return {"accuracy": round(correct / total, 4), "correct": correct, "n": total, "wrong": wrong,
            "frame": "640x480", **timings}


def run(quick: bool = False) -> dict:
    return {"speech": speech(quick), "gestures": gestures(quick)}


if __name__ == "__main__":
    import json
    print(json.dumps(run(), indent=1))
