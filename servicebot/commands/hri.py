"""Human-robot interaction commands: `say`, `listen`, `parse`, `gesture`.

    servicebot say TEXT [--wav OUT]
    servicebot listen [--wav FILE [FILE ...]] [--backend pocketsphinx|vosk] [--vosk-model DIR] [--free] [--json]
    servicebot parse "TEXT" [--json]
    servicebot gesture (--image FILE [FILE ...] | --landmarks FILE [FILE ...] | --video FILE | --camera) [--json]

With --json, `listen` prints one object per file {"file", "text", "intent"}, `gesture` one per input
{"file", "gesture", "hands", "persons", ...}; without --wav `listen` uses the microphone.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from servicebot.errors import UserError

HOUSE_HELP = "house file whose object and location names make the command language (default: assets/house.yaml)"


def _language(args):
    from servicebot.hri.commands import CommandLanguage
    from servicebot.house import DEFAULT_HOUSE, load_house

    return CommandLanguage.from_house(load_house(args.house or DEFAULT_HOUSE))


def _intent_text(intent) -> str:
    if intent is None:
        return "not understood"
    return f"{intent.action}" + (f" object={intent.object}" if intent.object else "") + (
        f" location={intent.location}" if intent.location else "")


def handle_say(args: argparse.Namespace) -> int:
    from servicebot.hri.speech_out import EspeakSpeaker

    if not args.text.strip():
        raise UserError("nothing to say; give the text, e.g. servicebot say \"hello\"")
    run_dir = Path(args.wav).parent if args.wav else Path("runs") / time.strftime("%Y%m%d-%H%M%S")
    with EspeakSpeaker(run_dir, voice=args.voice, rate=args.rate) as speaker:
        utterance = speaker.say(args.text, args.wav)
        utterance.wait()
    if utterance.error:
        raise UserError(f"could not say it ({utterance.error})")
    print(f"said '{utterance.text}' ({utterance.seconds:.2f} s) -> {utterance.wav}")
    return 0


def handle_listen(args: argparse.Namespace) -> int:
    from servicebot.hri.audio import load_speech
    from servicebot.hri.speech_in import listen_microphone, make_recognizer, recognize_samples

    language = _language(args)
    recordings = [load_speech(path) for path in args.wav or []]  # every file checked before models load
    recognizer = make_recognizer(args.backend, language, args.vosk_model, args.free)

    def report(source: str, text: str, intent) -> None:
        if args.json:
            print(json.dumps({"file": source, "text": text,
                              "intent": None if intent is None else intent.as_dict()}), flush=True)
        else:
            print(f"{source}: '{text}' -> {_intent_text(intent)}", flush=True)

    if args.wav:
        for path, samples in zip(args.wav, recordings):
            result = recognize_samples(recognizer, language, samples)
            report(str(path), result.text, result.intent)
        return 0
    if not args.json:
        print("listening on the microphone (Ctrl-C to stop)...", flush=True)
    listen_microphone(recognizer, language, lambda r: report("microphone", r.text, r.intent),
                      seconds=args.seconds)
    return 0


def handle_parse(args: argparse.Namespace) -> int:
    intent = _language(args).parse(args.text)
    if args.json:
        print(json.dumps(None if intent is None else intent.as_dict()))
    else:
        print(_intent_text(intent))
    return 0


def handle_gesture(args: argparse.Namespace) -> int:
    from servicebot.hri.gestures import (GestureRecognizer, GestureResult, classify_hand, load_landmarks,
                                         main_gesture, read_image, video_frames)

    def report(source: str, result: GestureResult) -> None:
        record = result.as_json(source)
        if args.json:
            print(json.dumps(record), flush=True)
        else:
            extra = f" ({record['direction']})" if record["direction"] else ""
            print(f"{source}: {record['gesture']}{extra}, {record['hands']} hand(s), "
                  f"{record['persons']} person(s)", flush=True)

    if args.landmarks:
        for path in args.landmarks:
            points, handedness = load_landmarks(path)
            hand = classify_hand(points, handedness)
            report(str(path), GestureResult(main_gesture([hand]), [hand], 0))
        return 0
    if args.image:
        images = [read_image(path) for path in args.image]  # every file checked before the models load
        with GestureRecognizer() as recognizer:
            for path, image in zip(args.image, images):
                report(str(path), recognizer.analyze(image))
        return 0
    source = args.video if args.video else args.camera_index
    name = str(args.video) if args.video else f"camera:{args.camera_index}"
    with GestureRecognizer(video=True) as recognizer:
        for index, frame in enumerate(video_frames(source, args.frames)):
            report(f"{name}#{index}", recognizer.analyze(frame))
    return 0


def register(subparsers) -> None:
    say = subparsers.add_parser("say", help="speak a text (espeak-ng) and write it as WAV",
                                description="Speak TEXT; the WAV goes to --wav OUT or to runs/<time>/.")
    say.add_argument("text", help="what to say")
    say.add_argument("--wav", type=Path, help="write the speech to this WAV file")
    say.add_argument("--voice", default="en-us", help="espeak-ng voice (en-us, en-gb, en+f2, ...)")
    say.add_argument("--rate", type=int, default=160, help="words per minute (default 160)")
    say.set_defaults(handler=handle_say)

    listen = subparsers.add_parser("listen", help="recognize spoken commands from WAV files or the microphone",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    listen.add_argument("--wav", type=Path, nargs="+", metavar="FILE", help="WAV files (any rate, channels)")
    listen.add_argument("--backend", choices=("pocketsphinx", "vosk"), default="pocketsphinx",
                        help="recognizer (default pocketsphinx, its bundled en-us model)")
    listen.add_argument("--vosk-model", metavar="DIR",
                        help="vosk model folder (or set SERVICEBOT_VOSK_MODEL); English models: "
                             "alphacephei.com/vosk/models, e.g. vosk-model-small-en-us-0.15, unzipped")
    listen.add_argument("--free", action="store_true", help="free decoding, no command grammar")
    listen.add_argument("--seconds", type=float, help="microphone: stop after this many seconds")
    listen.add_argument("--house", type=Path, help=HOUSE_HELP)
    listen.add_argument("--json", action="store_true", help="one JSON object per line per file")
    listen.set_defaults(handler=handle_listen)

    parse = subparsers.add_parser("parse", help="parse a typed command into an intent")
    parse.add_argument("text", help='a command, e.g. "robot take the drink to the kitchen"')
    parse.add_argument("--house", type=Path, help=HOUSE_HELP)
    parse.add_argument("--json", action="store_true", help="print the intent as JSON (null: not understood)")
    parse.set_defaults(handler=handle_parse)

    gesture = subparsers.add_parser("gesture", help="recognize hand gestures and persons (MediaPipe)")
    inputs = gesture.add_mutually_exclusive_group(required=True)
    inputs.add_argument("--image", type=Path, nargs="+", metavar="FILE", help="image files")
    inputs.add_argument("--landmarks", type=Path, nargs="+", metavar="FILE",
                        help='hand-landmark JSON files {"handedness", "landmarks": 21 x [x, y, z]}')
    inputs.add_argument("--video", type=Path, metavar="FILE", help="a video file")
    inputs.add_argument("--camera", action="store_true", help="the webcam")
    gesture.add_argument("--camera-index", type=int, default=0, help="webcam index (default 0)")
    gesture.add_argument("--frames", type=int, help="video/webcam: stop after this many frames")
    gesture.add_argument("--json", action="store_true", help="one JSON object per line per input")
    gesture.set_defaults(handler=handle_gesture)
