"""Speaking: text -> speech through pyttsx3's espeak-ng driver, without stalling the caller.

``Speaker.say(text)`` only puts the text on a queue and returns an :class:`Utterance` at once; one
worker thread owns the pyttsx3 engine (its driver loop must stay on one thread), synthesizes each
utterance to a WAV file in the run's folder, logs the text (``speech.log`` in that folder and the
``servicebot.hri`` logger) and, when the machine has an audio output device, plays the file through
sounddevice. So a behaviour tree ticking at 10 Hz never waits for speech; it may ``wait()`` on an
utterance when it must (e.g. before listening for the answer).

While an utterance plays, the speaker keeps a :class:`~servicebot.hri.speech_in.ListeningGate` closed
so the recognizer does not hear the robot itself.

Notes measured on this machine (pyttsx3 2.99, espeak-ng 1.51): ``save_to_file`` + ``runAndWait`` writes
a 22050 Hz mono WAV in ~15 ms; two ``save_to_file`` calls before one ``runAndWait`` write only the last
file, so the worker runs the loop once per utterance.
"""
from __future__ import annotations

import logging
import queue
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from servicebot.errors import UserError
from servicebot.hri.audio import read_wav

log = logging.getLogger("servicebot.hri")
SYNTHESIS_ATTEMPTS = 3


@dataclass
class Utterance:
    """One thing the robot says. ``done`` is set when its WAV is written (and played, if playing)."""

    text: str
    wav: Path | None = None
    seconds: float = 0.0  # length of the audio
    error: str | None = None
    done: threading.Event = field(default_factory=threading.Event, repr=False)

    def wait(self, timeout: float | None = None) -> bool:
        return self.done.wait(timeout)


class Speaker(Protocol):
    def say(self, text: str) -> Utterance: ...

    def wait(self, timeout: float | None = None) -> bool: ...

    def close(self) -> None: ...


def output_device_available() -> bool:
    try:
        import sounddevice
        sounddevice.query_devices(kind="output")
        return True
    except Exception:  # noqa: BLE001 - no PortAudio, or no device
        return False


def _quiet_pyttsx3() -> None:
    """pyttsx3's espeak driver prints "Audio saved to ..." on stdout: send it to the debug log instead."""
    from pyttsx3.drivers import espeak as espeak_driver
    espeak_driver.print = lambda *args, **kwargs: log.debug(" ".join(str(a) for a in args))


class EspeakSpeaker:
    """The pyttsx3 + espeak-ng speaker with its queue and worker (see the module docstring).

    ``voice`` is an espeak-ng voice name ("en-us", "en-gb", "en+f2"...), ``rate`` words per minute,
    ``play`` None = play when an output device exists.
    """

    def __init__(self, run_dir: str | Path, voice: str = "en-us", rate: int = 160, play: bool | None = None,
                 gate=None):
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.voice, self.rate = voice, rate
        self.play = output_device_available() if play is None else play
        self.gate = gate
        self.log_file = self.run_dir / "speech.log"
        self.spoken: list[Utterance] = []
        self._queue: "queue.Queue[tuple[Utterance, Path] | None]" = queue.Queue()
        self._count = 0
        self._ready = threading.Event()
        self._startup_error: str | None = None
        self._worker = threading.Thread(target=self._run, name="servicebot-speaker", daemon=True)
        self._worker.start()
        self._ready.wait(30)
        if self._startup_error:
            raise UserError(self._startup_error)

    # --- the caller's side: never blocks --------------------------------------------------------
    def say(self, text: str, wav: str | Path | None = None) -> Utterance:
        """Queue ``text``; its WAV goes to ``wav`` or to the run folder as say_NNNN.wav."""
        text = " ".join(str(text).split())
        self._count += 1
        utterance = Utterance(text)
        self.spoken.append(utterance)
        path = Path(wav) if wav else self.run_dir / f"say_{self._count:04d}.wav"
        self._queue.put((utterance, path))
        return utterance

    def wait(self, timeout: float | None = None) -> bool:
        """Wait until everything queued so far has been spoken."""
        end = None if timeout is None else time.monotonic() + timeout
        for utterance in list(self.spoken):
            left = None if end is None else max(0.0, end - time.monotonic())
            if not utterance.wait(left):
                return False
        return True

    def close(self) -> None:
        self._queue.put(None)
        self._worker.join(30)

    def __enter__(self) -> "EspeakSpeaker":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- the worker's side ------------------------------------------------------------------------
    def _run(self) -> None:
        try:
            import pyttsx3
            _quiet_pyttsx3()
            engine = pyttsx3.init("espeak")
            engine.setProperty("voice", self.voice)
            engine.setProperty("rate", self.rate)
            # espeak-ng synthesizes on its own thread (AUDIO_OUTPUT_RETRIEVAL) and pyttsx3's runAndWait
            # can return before the WAV is written (measured: 2 of 10 long sentences missing or empty);
            # the driver reports "finished-utterance" after writing it, so wait for that; and now and
            # then it ends an utterance early ("completed" False, an empty file): _speak then retries.
            self._finished = threading.Event()
            engine.connect("finished-utterance", lambda name=None, completed=True: self._finished.set())
        except Exception as error:  # noqa: BLE001 - missing libespeak-ng raises OSError/RuntimeError
            self._startup_error = (f"text-to-speech could not start ({error}); install espeak-ng and "
                                   "libespeak-ng1 (bin/servicebot does: apt-get install espeak-ng libespeak-ng1)")
            self._ready.set()
            return
        self._ready.set()
        while True:
            item = self._queue.get()
            if item is None:
                break
            utterance, path = item
            try:
                self._speak(engine, utterance, path)
            except Exception as error:  # noqa: BLE001 - a failed utterance must not kill the worker
                utterance.error = str(error)
                log.warning("could not say %r: %s", utterance.text, error)
            finally:
                utterance.done.set()

    def _speak(self, engine, utterance: Utterance, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        for attempt in range(SYNTHESIS_ATTEMPTS):
            self._finished.clear()
            path.unlink(missing_ok=True)
            engine.save_to_file(utterance.text, str(path))
            engine.runAndWait()
            finished = self._finished.wait(10.0 + 0.2 * len(utterance.text))
            try:
                samples, rate = read_wav(path)
                break
            except UserError:
                # Missing or empty: the driver's synthesis was cut short (see _run); say it again.
                if attempt == SYNTHESIS_ATTEMPTS - 1:
                    raise
                log.debug("espeak-ng gave no audio for %r (finished=%s); retrying", utterance.text, finished)
        utterance.wav, utterance.seconds = path, samples.shape[0] / rate
        log.info("say: %s (%s, %.2f s)", utterance.text, path, utterance.seconds)
        with open(self.log_file, "a", encoding="utf-8") as f:
            f.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')}\t{utterance.text}\t{path}\n")
        if self.play:
            self._play(samples, rate)

    def _play(self, samples, rate: int) -> None:
        import sounddevice
        if self.gate is not None:
            self.gate.close()
        try:
            sounddevice.play(samples, rate)
            sounddevice.wait()
        finally:
            if self.gate is not None:
                self.gate.open()


def synthesize(text: str, wav: str | Path, voice: str = "en-us", rate: int = 160) -> Utterance:
    """Say one text to one WAV file and wait for it (no playback): for the CLI and tests."""
    wav = Path(wav)
    with EspeakSpeaker(wav.parent, voice=voice, rate=rate, play=False) as speaker:
        utterance = speaker.say(text, wav)
        utterance.wait()
    if utterance.error:
        raise UserError(f"{wav}: could not synthesize speech ({utterance.error})")
    return utterance
