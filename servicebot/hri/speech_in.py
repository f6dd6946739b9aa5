"""Listening: 16 kHz mono speech -> text, with named backends behind one small interface.

Backends
--------
* ``pocketsphinx`` (the default): CMU's continuous HMM decoder with its bundled en-us acoustic model and
  dictionary, so nothing is downloaded. It decodes against the JSGF grammar generated from the house
  (:mod:`servicebot.hri.grammar`); ``free=True`` uses the bundled n-gram language model instead (much
  less accurate on synthesized speech, but it hears anything).
* ``vosk``: Kaldi models; give a model folder with ``--vosk-model DIR`` or ``SERVICEBOT_VOSK_MODEL``.
  English models (e.g. vosk-model-small-en-us-0.15, 40 MB) are published on the vosk site
  (alphacephei.com/vosk/models): download, unzip, pass the folder. It decodes against the grammar as a
  phrase list (words outside the model's vocabulary are dropped, with a warning naming them).

Why pocketsphinx needed tuning (measured in ``bench/hri.py``)
-----------------------------------------------------------
With its default settings and a plain JSGF grammar, pocketsphinx often returned only the beginning of a
command ("bring the drink to the living" for "... living room"): a *partial* hypothesis that never
reached the grammar's final state. Two things cause it. espeak-ng writes exact digital silence, whose
log energy is -inf-like and disturbs the feature normalisation, and the silence "filler" word that the
grammar search may insert anywhere is cheap (``silprob`` 0.005), so the search explains the last word
as silence. The remedy here, each part measured:

1. Dither: add +-1 LSB of noise to the samples, as a microphone would have (:func:`dither`). It is drawn
   from a fixed seed for each utterance, so the text depends on the audio alone (pocketsphinx's own
   ``dither`` option continues one random stream, and decoding the same audio twice could differ).
2. The utterance's own noise estimate. The en-us model's feat.params switches on pocketsphinx's noise
   removal, which keeps a running estimate of the noise spectrum from one utterance to the next: each
   command was decoded with the noise floor of the one before it (the bench puts a noisy command after
   every two clean ones), and decoding the same audio a second time gave better text than the first.
   So before each decoding the feature extraction is reset and the utterance is run through it once,
   against a one-word grammar (the cheapest search). On 360 utterances (seeds 0-4, steps 1 and 3 in
   place) 342 -> 347 exact intents, ~20 ms more per utterance.
3. Intent vote over the n-best list: the 30 best sentences are weighted by their scores and summed per
   intent; the best sentence of the heaviest intent is the answer
   (:meth:`PocketsphinxRecognizer.intent_vote`).
   The same intent is often spread over several entries ("to the shelf", "to shelf", other
   segmentations) that together outweigh a competitor, and the list may hold complete commands when
   the 1-best is cut off. 344 -> 347 of 360 with step 2 in place.
4. A second pass with ``silprob`` 1e-10 when the first gave no command: silence may still be inserted
   but no longer wins over a real word. (Only as a second pass: for one-word commands such as "stop" the
   cheap silence is needed to explain the pauses around the word.)
5. Grammar rescoring: if the hypothesis is still not a complete sentence of the language, the
   sentences within two words of it (edit distance) are force-aligned to the audio and the one with the
   best acoustic score is taken. So the answer is a sentence the robot understands, or nothing.

Measured with ``bench/hri.py`` (its set is seed 0; seeds 1-4 are held out and reported beside it):
seed 0 70/72 before and after this round, held-out 266/288 (92.4 %) -> 277/288 (96.2 %), mean ~50 -> ~70 ms
per utterance. What is left is systematic: "shelf" (en-029) and "home" (en-gb-x-rp) heard as "table" at
every speed, and no front-end setting below moves it (the best of all of them together on each
utterance would get 344 of 360 before step 2).

Microphone
----------
:func:`listen_microphone` reads 16 kHz from sounddevice (Debian libportaudio2), cuts the stream into
utterances with pocketsphinx's voice-activity endpointer (:func:`segment_utterances`), and drops all audio
that arrives while a :class:`ListeningGate` is closed - the speaker closes it while the robot talks, so
the robot does not listen to itself. The gate is checked in the stream's callback, when the audio
arrives: the reader falls behind while it decodes, and checking only when reading let the robot's own
words through once the gate had reopened. The stream is injectable (``open_stream``) for tests.
"""
from __future__ import annotations

import itertools
import json
import math
import os
import struct
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Iterator, Protocol

import numpy as np

from servicebot.errors import UserError
from servicebot.hri.audio import TARGET_RATE, load_speech
from servicebot.hri.commands import CommandLanguage, Intent
from servicebot.hri.grammar import (command_jsgf, command_phrases, confirmation_jsgf,
                                    missing_pronunciations, vosk_grammar)

BACKENDS = ("pocketsphinx", "vosk")
VOSK_MODEL_ENV = "SERVICEBOT_VOSK_MODEL"

#: The two decoding passes (see the module docstring): dithered, then also with silence made costly.
#: ``topn`` 12 (default 4): score each frame with the 12 best Gaussians of the semi-continuous model. 4 -> 8
#: was measured on seeds 0-2 (197 -> 201 of 216, ~20 % more time); 8 -> 12 on seeds 0-4 (339 -> 342 of 360,
#: seed 0 unchanged at 70; 16 also 342 but slower, 32 gave 340), ~20 % more time again.
#: Tried and not kept: wider beams (61/72), wip / pip / lw changes, fillprob, padding or trimming the
#: silence around the speech, voting over dither seeds or settings (the errors are systematic). Note that
#: ``cmn``, ``remove_noise`` and the other front-end keys given in Config are overridden by the model's
#: feat.params (it already says ``-cmn batch``): "batch CMN" tried before changed nothing for that reason.
#: Also tried for the last misses ("shelf" / "home" heard as "table" by en-029 / en-gb-x-rp), on the
#: bench's set (seed 0) and two held-out sets (seeds 3, 4; 216 utterances, 205 exact then): when only the
#: second pass gave a sentence, force-aligning the sentences one word away from it and taking the best
#: score - worse (188 of 216; the alignment score favours some words whatever was said) and ~200 ms more;
#: JSGF weights on the location words by their length (exp(-a * phones)) - 206 (a = 0.3) and 204 (a = 1.0)
#: of 216, within noise. Neither kept.
#: Then, on seeds 0-4 (360 utterances, 336 exact at the time; by speed 111 / 114 / 111 of 120 at
#: 130 / 175 / 220 wpm, so the misses are *not* mostly fast speech):
#: - slowing the audio down before decoding, pitch kept (sox ``tempo -s``, WSOLA), so that each phone
#:   gets more than the HMM's 3 frames: tempo 0.8 -> 321, 0.65 -> 321; at 220 wpm alone 110 and 112 of
#:   120 against 111 - no gain even where it should help, so no in-process stretcher was written;
#: - a higher frame rate: ``frate`` 125 -> 330, 150 -> 319, 125 with ``wlen`` 0.02 -> 323;
#: - vocal-tract-length warping (``warp_type`` inverse_linear): 0.9 -> 327, 1.1 -> 335 for every utterance;
#:   per utterance, the best-scored of 3 warps (0.95 / 1 / 1.05) -> 340 and of 7 (0.85..1.15) -> 341, for 3
#:   to 7 decodings - too slow for +1 %;
#: - noise removal off (a feat.params copy): 338-341 over three dither seeds, against 337-340 with it on,
#:   before step 2; with step 2, keeping it on is better (347 against 339);
#: - a second-pass ``silprob`` of 1e-4 / 1e-6 / 1e-8 / 1e-14: 336 / 337 / 339 / 339 (1e-10: 339);
#: - ``varfloor`` 1e-3 / 1e-2, ``mixwfloor`` 1e-4: no change at all.
POCKETSPHINX_FIRST_PASS = {"topn": 12}
POCKETSPHINX_SECOND_PASS = {"silprob": 1e-10, "topn": 12}
#: A one-word grammar: decoding against it is the cheapest way to run the utterance through the decoder's
#: feature extraction, so that its noise estimate is the utterance's own (module docstring, step 2).
NOISE_ESTIMATE_SEARCH = "noise_estimate"
NOISE_ESTIMATE_JSGF = "#JSGF V1.0;\ngrammar noise_estimate;\npublic <any> = a;\n"
#: The dither noise is drawn afresh from this seed for every utterance (see :func:`dither`).
DITHER_SEED = 1
#: Intent voting over the n-best list (module docstring, step 3): how many entries, and the exponent that
#: turns pocketsphinx's per-entry score p (a number in (0, 1], the exp of a scaled log score) into a
#: weight (p / p_best) ** NBEST_SCALE. Chosen on held-out seeds 1 and 2 only (n 10..100 and scale
#: 10..300 all gave 139-140 of 144 there, the 1-best 136); seeds 0, 3 and 4 were then checked untouched.
NBEST_SIZE = 30
NBEST_SCALE = 100.0
#: How far (in words) a rescoring candidate may be from the first-pass hypothesis.
RESCORE_MAX_EDITS = 2
RESCORE_MAX_CANDIDATES = 16


@dataclass
class Recognition:
    """What was heard: the text (may be ""), its intent (None = not understood) and decode time."""

    text: str
    intent: Intent | None
    seconds: float = 0.0
    rescored: bool = False


class Recognizer(Protocol):
    """16 kHz mono int16 samples -> text. Every backend has a ``name`` and ``recognize``."""

    name: str

    def recognize(self, samples: np.ndarray, grammar: str = "command") -> str: ...


def word_edit_distance(a: list[str], b: list[str]) -> int:
    """Levenshtein distance between two word sequences."""
    previous = list(range(len(b) + 1))
    for i, word_a in enumerate(a, 1):
        current = [i]
        for j, word_b in enumerate(b, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (word_a != word_b)))
        previous = current
    return previous[-1]


def dither(samples: np.ndarray, seed: int = DITHER_SEED) -> np.ndarray:
    """``samples`` plus independent noise of -1, 0 or +1 LSB, the same noise for the same seed.

    pocketsphinx's own ``dither`` option draws from one random stream for the decoder's whole life, so
    the noise an utterance gets depends on how many samples came before it, and so does the text
    (measured: 5 of 144 utterances decoded differently when decoded twice in a row). Drawing it here
    from a fixed seed makes the result a function of the audio alone.
    """
    noise = np.random.default_rng(seed).integers(-1, 2, size=samples.shape)
    return np.clip(samples.astype(np.int32) + noise, -32768, 32767).astype(np.int16)


class PocketsphinxRecognizer:
    """pocketsphinx with its bundled en-us model, restricted to the command grammar (or free decoding).

    ``tuned=True`` decodes in up to two passes and then rescores (see the module docstring);
    ``tuned=False, rescore=False`` is the plain decoder, kept as the benchmark's baseline. Extra
    keyword arguments are pocketsphinx settings applied to every pass.
    """

    name = "pocketsphinx"

    def __init__(self, language: CommandLanguage, free: bool = False, tuned: bool = True,
                 rescore: bool = True, **config):
        try:
            from pocketsphinx import Config, Decoder
        except ImportError as error:  # pragma: no cover - the package is a dependency
            raise UserError(f"pocketsphinx is not installed ({error}); run bin/servicebot to set up") from None
        self.language = language
        self.free = free
        self.rescore = rescore and not free
        self.tuned = tuned
        passes = [POCKETSPHINX_FIRST_PASS, POCKETSPHINX_SECOND_PASS] if tuned else [{}]
        self.added_words: dict[str, str] = {}
        self.decoders = []
        for settings in passes:
            decoder_config = Config()
            for key, value in {"loglevel": "FATAL", **settings, **config}.items():
                decoder_config[key] = value
            decoder = Decoder(decoder_config)
            if not self.added_words:
                self.added_words = missing_pronunciations(language.words(),
                                                          lambda w, d=decoder: d.lookup_word(w) is not None)
            for word, phones in self.added_words.items():
                decoder.add_word(word, phones, True)
            decoder.add_jsgf_string("command", command_jsgf(language))
            decoder.add_jsgf_string(NOISE_ESTIMATE_SEARCH, NOISE_ESTIMATE_JSGF)
            decoder.add_jsgf_string("confirmation", confirmation_jsgf())
            self.decoders.append(decoder)
        self.decoder = self.decoders[-1]
        # Every sentence of the grammar (optional words said or not): the rescoring candidates.
        self._sentences = {p: p.split() for p in command_phrases(language) if p != "[unk]"}

    def _decode(self, decoder, samples: np.ndarray, search: str | None) -> str:
        if self.tuned:
            self._estimate_noise(decoder, samples)
        if search is None:
            decoder.activate_search()  # the default search: the bundled n-gram model
        else:
            decoder.activate_search(search)
        decoder.start_utt()
        decoder.process_raw(np.ascontiguousarray(samples, dtype=np.int16).tobytes(), False, True)
        decoder.end_utt()
        hyp = decoder.hyp()
        return hyp.hypstr if hyp is not None else ""

    @staticmethod
    def _estimate_noise(decoder, samples: np.ndarray) -> None:
        """Reset the decoder's feature extraction and run the utterance through it once.

        pocketsphinx's noise removal (on in the en-us model's feat.params) keeps a running estimate of
        the noise spectrum *across* utterances: without this, an utterance was decoded with the noise
        floor of the one before it (a clean command after a noisy one, or the reverse), and decoding
        the same audio twice gave different text."""
        decoder.reinit_feat()
        decoder.activate_search(NOISE_ESTIMATE_SEARCH)
        decoder.start_utt()
        decoder.process_raw(np.ascontiguousarray(samples, dtype=np.int16).tobytes(), False, True)
        decoder.end_utt()

    def _align_score(self, samples: np.ndarray, text: str) -> float | None:
        self.decoder.set_align_text(text)
        self.decoder.start_utt()
        self.decoder.process_raw(np.ascontiguousarray(samples, dtype=np.int16).tobytes(), False, True)
        self.decoder.end_utt()
        hyp = self.decoder.hyp()
        return hyp.score if hyp is not None and hyp.hypstr else None

    def rescore_candidates(self, hypothesis: str) -> list[str]:
        """Grammar sentences within RESCORE_MAX_EDITS words of ``hypothesis``: closest first, and among
        equally close ones those that complete the hypothesis (the usual failure is a cut-off end)."""
        words = hypothesis.split()
        scored = sorted((word_edit_distance(words, sentence_words), sentence_words[:len(words)] != words, sentence)
                        for sentence, sentence_words in self._sentences.items())
        return [s for d, _, s in scored if d <= RESCORE_MAX_EDITS][:RESCORE_MAX_CANDIDATES]

    def _complete(self, text: str, grammar: str) -> bool:
        if grammar == "command":
            return self.language.parse(text) is not None
        return bool(text)

    def intent_vote(self, decoder) -> str | None:
        """The best-scored sentence of the intent with the most weight among the decoder's NBEST_SIZE
        best sentences (each weighted by its score, see NBEST_SCALE), or None when none is a command.

        The 1-best sentence alone throws away that the same intent is often spread over several
        entries ("to the shelf", "to shelf", other segmentations) that together outweigh a competitor,
        and that the n-best list may hold complete commands when the 1-best is cut off."""
        weights: dict[Intent, float] = {}
        best: dict[Intent, tuple[float, str]] = {}
        entries = [(hyp.hypstr, math.log(max(hyp.score, 1e-300)))
                   for hyp in itertools.islice(decoder.nbest(), NBEST_SIZE)]
        entries = [(text, log_score, self.language.parse(text)) for text, log_score in entries]
        entries = [e for e in entries if e[2] is not None]
        if not entries:
            return None
        top = max(log_score for _, log_score, _ in entries)
        for text, log_score, intent in entries:
            weights[intent] = weights.get(intent, 0.0) + math.exp(NBEST_SCALE * (log_score - top))
            if intent not in best or log_score > best[intent][0]:
                best[intent] = (log_score, text)
        return best[max(weights, key=weights.get)][1]

    def recognize_detailed(self, samples: np.ndarray, grammar: str = "command") -> tuple[str, bool]:
        """The text and whether grammar rescoring replaced the decoders' hypothesis."""
        if samples.size == 0:
            return "", False
        if self.tuned:
            samples = dither(samples)
        if self.free:
            return self._decode(self.decoders[0], samples, None), False
        text = ""
        for decoder in self.decoders:
            text = self._decode(decoder, samples, grammar)
            if self.tuned and grammar == "command":
                voted = self.intent_vote(decoder)
                if voted is not None:
                    return voted, False
            elif self._complete(text, grammar):
                return text, False
        if not self.rescore or grammar != "command":
            return text, False
        best, best_score = text, None
        for candidate in self.rescore_candidates(text):
            score = self._align_score(samples, candidate)
            if score is not None and (best_score is None or score > best_score):
                best, best_score = candidate, score
        return best, best_score is not None

    def recognize(self, samples: np.ndarray, grammar: str = "command") -> str:
        return self.recognize_detailed(samples, grammar)[0]


# --- vosk ------------------------------------------------------------------------------------------

def resolve_vosk_model(model_dir: str | Path | None) -> Path:
    """The model folder from the argument or SERVICEBOT_VOSK_MODEL, checked, or one clear UserError."""
    given = model_dir if model_dir else os.environ.get(VOSK_MODEL_ENV)
    how = ("download a model (e.g. vosk-model-small-en-us-0.15 from alphacephei.com/vosk/models), "
           f"unzip it and pass the folder with --vosk-model DIR or {VOSK_MODEL_ENV}=DIR")
    if not given:
        raise UserError(f"the vosk backend needs a model folder; {how}")
    path = Path(given).expanduser()
    if not path.is_dir():
        raise UserError(f"vosk model folder {path} does not exist; {how}")
    if not (path / "am" / "final.mdl").is_file() and not (path / "final.mdl").is_file():
        raise UserError(f"{path} is not a vosk model folder (no am/final.mdl); {how}")
    return path


def vosk_vocabulary(model_dir: Path) -> set[str] | None:
    """The words a vosk model can recognize, from graph/words.txt or the symbol table inside Gr.fst.

    A grammar word outside it is silently useless, so callers warn about such words. None when the
    model keeps its vocabulary in neither place (then nothing is checked).
    """
    words_txt = model_dir / "graph" / "words.txt"
    if words_txt.is_file():
        return {line.split()[0] for line in words_txt.read_text(encoding="utf-8").splitlines() if line.strip()}
    gr_fst = model_dir / "graph" / "Gr.fst"
    if not gr_fst.is_file():
        return None
    try:
        return _fst_output_symbols(gr_fst)
    except (struct.error, ValueError, UnicodeDecodeError):
        return None


def _fst_output_symbols(path: Path) -> set[str]:
    """Read the output symbol table of an OpenFst binary file (header, then input/output tables)."""
    fst_magic, symbols_magic = 2125659606, 2125658996
    has_input, has_output = 1, 2
    with open(path, "rb") as f:
        def int32() -> int:
            return struct.unpack("<i", f.read(4))[0]

        def int64() -> int:
            return struct.unpack("<q", f.read(8))[0]

        def string() -> str:
            return f.read(int32()).decode("utf-8")

        def table() -> set[str]:
            if int32() != symbols_magic:
                raise ValueError("not a symbol table")
            string()  # name
            int64()  # available key
            words = set()
            for _ in range(int64()):
                words.add(string())
                int64()
            return words

        if int32() != fst_magic:
            raise ValueError("not an OpenFst file")
        string(), string()  # fst type, arc type
        int32()  # version
        flags = int32()
        for _ in range(4):  # properties, start, number of states, number of arcs
            int64()
        input_symbols = table() if flags & has_input else None
        return table() if flags & has_output else (input_symbols or set())


class VoskRecognizer:
    """vosk (Kaldi) with a model folder, restricted to a phrase list (or free decoding)."""

    name = "vosk"

    def __init__(self, model_dir: str | Path | None, phrases: list[str] | None = None,
                 confirmation_phrases: list[str] | None = None, free: bool = False):
        path = resolve_vosk_model(model_dir)
        try:
            import vosk
        except ImportError as error:  # pragma: no cover - the package is a dependency
            raise UserError(f"vosk is not installed ({error}); run bin/servicebot to set up") from None
        vosk.SetLogLevel(-1)
        try:
            self.model = vosk.Model(str(path))
        except Exception as error:  # noqa: BLE001 - vosk raises a bare Exception
            raise UserError(f"{path}: vosk could not load this model ({error}); "
                            "check the folder is a complete, unzipped vosk model") from None
        self._vosk = vosk
        self.model_dir = path
        self.free = free
        vocabulary = vosk_vocabulary(path)
        self.unknown_words: set[str] = set()
        self.grammars: dict[str, str | None] = {}
        for name, phrase_list in (("command", phrases), ("confirmation", confirmation_phrases)):
            if phrase_list is None:
                continue
            kept = phrase_list
            if vocabulary is not None:
                self.unknown_words |= {w for p in phrase_list if p != "[unk]" for w in p.split()
                                       if w not in vocabulary}
                kept = [p for p in phrase_list if p == "[unk]" and "[unk]" in vocabulary
                        or p != "[unk]" and all(w in vocabulary for w in p.split())]
            self.grammars[name] = vosk_grammar(kept)

    def recognize(self, samples: np.ndarray, grammar: str = "command") -> str:
        if samples.size == 0:
            return ""
        spec = None if self.free else self.grammars.get(grammar)
        recognizer = (self._vosk.KaldiRecognizer(self.model, TARGET_RATE) if spec is None
                      else self._vosk.KaldiRecognizer(self.model, TARGET_RATE, spec))
        recognizer.AcceptWaveform(np.ascontiguousarray(samples, dtype=np.int16).tobytes())
        text = json.loads(recognizer.FinalResult()).get("text", "")
        return " ".join(w for w in text.split() if w != "[unk]")


def make_recognizer(backend: str, language: CommandLanguage, vosk_model: str | Path | None = None,
                    free: bool = False) -> Recognizer:
    """The named backend, ready to decode commands of ``language``."""
    if backend == "pocketsphinx":
        return PocketsphinxRecognizer(language, free=free)
    if backend == "vosk":
        from servicebot.hri.commands import NO_WORDS, YES_WORDS
        return VoskRecognizer(vosk_model, command_phrases(language), list(YES_WORDS + NO_WORDS) + ["[unk]"],
                              free=free)
    raise UserError(f"unknown speech backend '{backend}'; known backends: {', '.join(BACKENDS)}")


def recognize_file(recognizer: Recognizer, language: CommandLanguage, path: str | Path) -> Recognition:
    """Load a WAV (any rate / channels), decode it and parse the text."""
    return recognize_samples(recognizer, language, load_speech(path))


def recognize_samples(recognizer: Recognizer, language: CommandLanguage, samples: np.ndarray) -> Recognition:
    """Decode 16 kHz mono int16 samples and parse the text."""
    start = time.perf_counter()
    if isinstance(recognizer, PocketsphinxRecognizer):
        text, rescored = recognizer.recognize_detailed(samples)
    else:
        text, rescored = recognizer.recognize(samples), False
    return Recognition(text, language.parse(text), time.perf_counter() - start, rescored)


# --- live audio ------------------------------------------------------------------------------------

class ListeningGate:
    """Open = listening. The speaker closes it while the robot talks so it does not hear itself."""

    def __init__(self, tail_seconds: float = 0.3):
        self._open = threading.Event()
        self._open.set()
        self._holders = 0
        self._lock = threading.Lock()
        self.tail_seconds = tail_seconds  # the room's echo keeps sounding a moment after playback
        self._reopen_at = 0.0

    @property
    def is_open(self) -> bool:
        return self._open.is_set() and time.monotonic() >= self._reopen_at

    def close(self) -> None:
        with self._lock:
            self._holders += 1
            self._open.clear()

    def open(self) -> None:
        with self._lock:
            self._holders = max(0, self._holders - 1)
            if self._holders == 0:
                self._reopen_at = time.monotonic() + self.tail_seconds
                self._open.set()

    @contextmanager
    def muted(self):
        self.close()
        try:
            yield
        finally:
            self.open()


def segment_utterances(frames: Iterable[bytes], gate: ListeningGate | None = None,
                       vad_mode: int = 3, window: float = 0.3) -> Iterator[np.ndarray]:
    """Cut a 16 kHz int16 stream into utterances with pocketsphinx's VAD endpointer.

    ``vad_mode`` 3 is the most aggressive: with the lower modes a little background noise after the
    first word kept the endpointer "in speech" for ever.

    ``frames`` may come in any sizes; they are re-cut to the endpointer's frame size. Audio that
    arrives while ``gate`` is closed is dropped (and ends an utterance in progress); so does an empty
    chunk, which :func:`microphone_frames` sends where it dropped audio heard while the gate was closed.
    """
    from pocketsphinx import Endpointer

    endpointer = Endpointer(window=window, vad_mode=vad_mode, sample_rate=TARGET_RATE)
    size = endpointer.frame_bytes
    pending, speech = b"", []
    for chunk in frames:
        if not chunk or gate is not None and not gate.is_open:
            pending = b""
            if speech:
                yield np.frombuffer(b"".join(speech), dtype=np.int16)
                speech = []
            continue
        pending += chunk
        while len(pending) >= size:
            frame, pending = pending[:size], pending[size:]
            was_in_speech = endpointer.in_speech
            out = endpointer.process(frame)
            if out is not None:
                speech.append(out)
            if was_in_speech and not endpointer.in_speech and speech:
                yield np.frombuffer(b"".join(speech), dtype=np.int16)
                speech = []
    if endpointer.in_speech:
        out = endpointer.end_stream(pending)
        if out is not None:
            speech.append(out)
    if speech:
        yield np.frombuffer(b"".join(speech), dtype=np.int16)


def microphone_available() -> bool:
    """True when sounddevice loads and there is an input device."""
    try:
        import sounddevice
        sounddevice.query_devices(kind="input")
        return True
    except Exception:  # noqa: BLE001 - OSError without libportaudio, PortAudioError without a device
        return False


def microphone_frames(seconds: float | None = None, device: int | str | None = None,
                      block: float = 0.03, gate: ListeningGate | None = None,
                      open_stream: Callable[..., object] | None = None) -> Iterator[bytes]:
    """16 kHz mono int16 blocks from the microphone, for ``seconds`` (None: until interrupted or the
    stream stops).

    A block that arrives while ``gate`` is closed is replaced by an empty chunk (a gap that ends the
    utterance in :func:`segment_utterances`). The check is made when the block arrives, not when it is
    read: the reader lags behind while it decodes, and by then the gate may be open again.

    ``open_stream`` makes the input stream (default ``sounddevice.RawInputStream``; it is called with
    sounddevice's keyword arguments, used as a context manager, fed through ``callback`` and watched
    through ``active``): tests pass a stand-in, as there is no audio device.
    """
    if open_stream is None:
        try:
            import sounddevice
        except OSError as error:
            raise UserError(f"the microphone needs PortAudio ({error}); install it: apt-get install libportaudio2") \
                from None
        if not microphone_available():
            raise UserError("no microphone (no audio input device); pass recordings with --wav FILE ...")
        open_stream = sounddevice.RawInputStream
    import queue

    blocks: "queue.Queue[bytes]" = queue.Queue()

    def heard(data, frames, time_info, status) -> None:  # sounddevice's callback, on its audio thread
        blocks.put(bytes(data) if gate is None or gate.is_open else b"")

    with open_stream(samplerate=TARGET_RATE, channels=1, dtype="int16", device=device,
                     blocksize=int(TARGET_RATE * block), callback=heard) as stream:
        end = None if seconds is None else time.monotonic() + seconds
        while end is None or time.monotonic() < end:
            try:
                yield blocks.get(timeout=0.5)
            except queue.Empty:
                if not stream.active:  # the device went away (or a stand-in ran out of audio)
                    return


def listen_microphone(recognizer: Recognizer, language: CommandLanguage,
                      on_result: Callable[[Recognition], None], gate: ListeningGate | None = None,
                      seconds: float | None = None, device: int | str | None = None,
                      open_stream: Callable[..., object] | None = None) -> None:
    """Decode each utterance heard on the microphone and hand the result to ``on_result``.

    ``open_stream`` stands in for sounddevice's input stream (see :func:`microphone_frames`)."""
    frames = microphone_frames(seconds, device, gate=gate, open_stream=open_stream)
    for utterance in segment_utterances(frames, gate):
        start = time.perf_counter()
        text = recognizer.recognize(utterance)
        on_result(Recognition(text, language.parse(text), time.perf_counter() - start))
