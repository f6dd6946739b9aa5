"""Voice input for missions: where the robot's next utterance comes from, decoded off the tick thread.

A behaviour tree is ticked 20 times per second of sim time and no tick may wait for a recognizer
(pocketsphinx takes about a second per utterance here). So a behaviour asks for "the next thing the
person says" with :meth:`VoiceInput.request` and gets a :class:`Listening` handle at once; a worker
thread fills it in, and the behaviour polls it on later ticks::

    listening = voice.request("command")     # or "confirmation" for a yes / no answer
    ...                                      # every tick:
    if listening.state == DONE: text = listening.heard.text

A handle goes ``WAITING`` (nothing said yet) -> ``DECODING`` (speech received, the recognizer works)
-> ``DONE``; a scripted source with nothing left to say answers ``EXHAUSTED``. Behaviours count their
timeouts only while a handle is WAITING, so the sim-time outcome does not depend on how fast this
machine decodes.

Sources
-------
* :class:`ScriptedVoiceInput` - an ordered list of typed texts and WAV files (``--text`` and ``--wav`` on
  the command line; tests). A typed text is its own transcript; a WAV file is decoded with the grammar
  the request names (the command grammar or the yes / no grammar), as a microphone utterance would be.
  Every file is read when the source is made, so a broken file is one clear error before the mission.
* :class:`MicrophoneVoiceInput` - live audio cut into utterances by pocketsphinx's voice-activity
  endpointer; speech heard while no request is open is dropped (it was not said to a listening robot),
  and the :class:`~servicebot.hri.speech_in.ListeningGate` the speaker closes while the robot talks
  keeps the robot from hearing itself. ``live`` is True: behaviours then also wait in wall-clock time,
  because a person speaks in real time however fast the simulator runs.
"""
from __future__ import annotations

import logging
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Protocol

import numpy as np

from servicebot.hri.audio import load_speech
from servicebot.hri.commands import CommandLanguage

log = logging.getLogger("servicebot.hri")

WAITING, DECODING, DONE, EXHAUSTED = "waiting", "decoding", "done", "exhausted"
GRAMMARS = ("command", "confirmation")


@dataclass
class Heard:
    """One utterance as text: what was typed, or what the recognizer made of the audio."""

    text: str
    source: str  # "typed", the WAV file's path, or "microphone"
    decode_seconds: float = 0.0  # wall time the recognizer took (0 for typed text)


@dataclass
class Listening:
    """One open request for an utterance; a worker thread moves it from WAITING to DONE."""

    grammar: str
    state: str = WAITING
    heard: Heard | None = None
    error: str | None = None
    cancelled: bool = False
    done: threading.Event = field(default_factory=threading.Event, repr=False)

    def finish(self, heard: Heard | None = None, error: str | None = None, state: str = DONE) -> None:
        self.heard, self.error, self.state = heard, error, state
        self.done.set()

    def cancel(self) -> None:
        """The behaviour no longer wants the answer (stopped, timed out): a late result is dropped."""
        self.cancelled = True


class VoiceInput(Protocol):
    #: True when a person speaks in real time (a microphone): timeouts then also wait in wall time.
    live: bool

    def request(self, grammar: str = "command") -> Listening: ...

    def close(self) -> None: ...


class _Decoder:
    """A recognizer made on first use inside the one worker thread that uses it (loading takes ~1 s)."""

    def __init__(self, language: CommandLanguage, backend: str = "pocketsphinx", vosk_model: str | None = None,
                 recognizer=None):
        self.language, self.backend, self.vosk_model = language, backend, vosk_model
        self._recognizer = recognizer

    def load(self) -> None:
        if self._recognizer is None:
            from servicebot.hri.speech_in import make_recognizer

            self._recognizer = make_recognizer(self.backend, self.language, self.vosk_model)

    def __call__(self, samples: np.ndarray, grammar: str) -> str:
        self.load()
        if hasattr(self._recognizer, "recognize_detailed"):
            return self._recognizer.recognize_detailed(samples, grammar)[0]
        return self._recognizer.recognize(samples, grammar)


def _check_grammar(grammar: str) -> None:
    if grammar not in GRAMMARS:
        raise ValueError(f"unknown grammar '{grammar}'; known: {', '.join(GRAMMARS)}")


class ScriptedVoiceInput:
    """Typed texts and WAV files, said one per request in the order given.

    ``items`` are strings (typed text) or ``Path`` objects (WAV files); an item may also be a pair
    ``(grammar, item)``: then only a request with that grammar takes it (e.g. a typed "yes" kept for the
    confirmation question, never taken as a command). ``recognizer`` replaces the default pocketsphinx
    one (tests, vosk).
    """

    live = False

    def __init__(self, items: Iterable[str | Path], language: CommandLanguage, backend: str = "pocketsphinx",
                 vosk_model: str | None = None, recognizer=None):
        self._items: list[tuple[str, str, np.ndarray | None, str | None]] = []
        for item in items:
            only_for = None
            if isinstance(item, tuple):
                only_for, item = item
                _check_grammar(only_for)
            if isinstance(item, Path):
                self._items.append(("wav", str(item), load_speech(item), only_for))  # a bad file fails here
            else:
                self._items.append(("text", str(item), None, only_for))
        self._decode = _Decoder(language, backend, vosk_model, recognizer)
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="servicebot-listen")
        self.requests: list[Listening] = []

    @classmethod
    def from_lists(cls, texts: Iterable[str] = (), wavs: Iterable[str | Path] = (), **kwargs) -> "ScriptedVoiceInput":
        """Texts first, then WAV files (the order ``--text`` and ``--wav`` are said in)."""
        return cls([*texts, *(Path(w) for w in wavs)], **kwargs)

    @property
    def remaining(self) -> int:
        return len(self._items)

    def warm_up(self) -> None:
        """Load the recognizer in the worker now if a WAV file is to be decoded (returns at once)."""
        if any(item[0] == "wav" for item in self._items):
            self._worker.submit(self._decode.load)

    def request(self, grammar: str = "command") -> Listening:
        _check_grammar(grammar)
        listening = Listening(grammar)
        self.requests.append(listening)
        index = next((i for i, item in enumerate(self._items) if item[3] in (None, grammar)), None)
        if index is None:
            listening.finish(state=EXHAUSTED)  # nothing (more) that answers this question
            return listening
        kind, source, samples, _ = self._items.pop(index)
        if kind == "text":
            listening.finish(Heard(source, "typed"))
            return listening
        listening.state = DECODING
        self._worker.submit(self._run, listening, source, samples)
        return listening

    def _run(self, listening: Listening, source: str, samples: np.ndarray) -> None:
        start = time.perf_counter()
        try:
            text = self._decode(samples, listening.grammar)
        except Exception as error:  # noqa: BLE001 - reported on the handle, the mission decides
            log.warning("could not decode %s: %s", source, error)
            listening.finish(error=f"{source}: {error}")
            return
        listening.finish(Heard(text, source, time.perf_counter() - start))

    def close(self) -> None:
        self._worker.shutdown(wait=True, cancel_futures=True)


class MicrophoneVoiceInput:
    """Live speech: utterances cut from an audio stream by voice activity, decoded as they end.

    ``frames`` makes the stream of 16 kHz mono int16 blocks (default: the microphone, read by
    sounddevice); a test can pass blocks of a WAV file. The stream starts at :meth:`warm_up` (a
    behaviour's setup) or the first request.
    """

    live = True

    def __init__(self, language: CommandLanguage, frames: Callable[[], Iterable[bytes]] | None = None,
                 gate=None, backend: str = "pocketsphinx", vosk_model: str | None = None, recognizer=None):
        from servicebot.hri.speech_in import ListeningGate, microphone_frames

        self.gate = gate if gate is not None else ListeningGate()
        # The gate is checked as audio arrives (see microphone_frames): words the robot says while the reader
        # is busy decoding must not be heard once the gate reopens.
        self._frames = frames or (lambda: microphone_frames(gate=self.gate))
        self._decode = _Decoder(language, backend, vosk_model, recognizer)
        self._lock = threading.Lock()
        self._open: Listening | None = None
        self._thread: threading.Thread | None = None
        self._stopping = threading.Event()
        self.error: str | None = None
        self.requests: list[Listening] = []

    def warm_up(self) -> None:
        """Load the recognizer and open the stream now, so the first words are not lost (returns at once)."""
        with self._lock:
            self._start()

    def _start(self) -> None:
        if self._thread is None and not self.error:
            self._thread = threading.Thread(target=self._run, name="servicebot-microphone", daemon=True)
            self._thread.start()

    def request(self, grammar: str = "command") -> Listening:
        _check_grammar(grammar)
        listening = Listening(grammar)
        self.requests.append(listening)
        with self._lock:
            if self._open is not None:
                self._open.cancel()
            self._open = listening
            if self.error:
                listening.finish(error=self.error)
            else:
                self._start()
        return listening

    def _run(self) -> None:
        from servicebot.hri.speech_in import segment_utterances

        try:
            self._decode.load()
            for utterance in segment_utterances(self._frames(), self.gate):
                if self._stopping.is_set():
                    break
                with self._lock:
                    listening = self._open
                    if listening is None or listening.cancelled or listening.state != WAITING:
                        continue  # nobody asked: speech not meant for the robot
                    listening.state = DECODING
                start = time.perf_counter()
                text = self._decode(utterance, listening.grammar)
                with self._lock:
                    if self._open is listening:
                        self._open = None
                listening.finish(Heard(text, "microphone", time.perf_counter() - start))
        except Exception as error:  # noqa: BLE001 - no device, PortAudio errors: report on the handle
            self.error = f"microphone: {error}"
            log.warning("%s", self.error)
            with self._lock:
                if self._open is not None and not self._open.done.is_set():
                    self._open.finish(error=self.error)

    def close(self) -> None:
        self._stopping.set()
