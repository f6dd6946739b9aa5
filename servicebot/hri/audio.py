"""Audio in: WAV files of any rate and channel count -> 16 kHz mono 16-bit samples for the recognizers.

Both recognizers (pocketsphinx's en-us model and vosk's models) expect 16 kHz mono. A file recorded at
22.05, 44.1 or 48 kHz is brought there with :func:`scipy.signal.resample_poly`, which up-samples by an
integer ``up``, low-pass filters (a Kaiser-windowed FIR at the new Nyquist frequency) and down-samples by
``down``: the filter removes what would otherwise fold back (alias) into the speech band. Plain linear
interpolation skips that filter and measurably hurts recognition. Channels are averaged.

Every way a file can be unusable (missing, empty, not a WAV, truncated, no samples) is one
:class:`~servicebot.errors.UserError` naming the file and the fix.
"""
from __future__ import annotations

import io
import math
import wave
from pathlib import Path

import numpy as np
from scipy.io import wavfile
from scipy.signal import resample_poly

from servicebot.errors import UserError

TARGET_RATE = 16000


def read_wav(path: str | Path) -> tuple[np.ndarray, int]:
    """Samples as float32 in [-1, 1], shape (n,) or (n, channels), and the sample rate."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such audio file; give the path of a WAV file")
    data = path.read_bytes()
    if not data:
        raise UserError(f"{path}: the file is empty; record or synthesize a WAV file (e.g. espeak-ng -w)")
    if data[:4] not in (b"RIFF", b"RIFX", b"RF64") or data[8:12] != b"WAVE":
        raise UserError(f"{path}: not a WAV file (no RIFF/WAVE header); convert it, e.g. "
                        f"'sox {path.name} -r 16000 -c 1 out.wav'")
    try:
        rate, samples = wavfile.read(io.BytesIO(data))
    except Exception as error:  # noqa: BLE001 - scipy raises ValueError, struct.error, EOFError...
        try:  # the standard library reads some truncated files scipy refuses
            samples, rate = _read_with_wave(data)
        except Exception:  # noqa: BLE001
            raise UserError(f"{path}: broken WAV file ({error}); re-record or convert it with sox") from None
    samples = _to_float(np.asarray(samples))
    if samples.shape[0] == 0:
        raise UserError(f"{path}: the WAV file has no samples; record or synthesize it again")
    if rate <= 0:
        raise UserError(f"{path}: the WAV file says its sample rate is {rate}; convert it with sox")
    return samples, int(rate)


def _read_with_wave(data: bytes) -> tuple[np.ndarray, int]:
    with wave.open(io.BytesIO(data)) as wav:
        width, channels, rate = wav.getsampwidth(), wav.getnchannels(), wav.getframerate()
        frames = wav.readframes(wav.getnframes())
    if width != 2:
        raise ValueError(f"{8 * width}-bit samples")
    samples = np.frombuffer(frames[: len(frames) // (2 * channels) * 2 * channels], dtype="<i2")
    return samples.reshape(-1, channels) if channels > 1 else samples, rate


def _to_float(samples: np.ndarray) -> np.ndarray:
    if samples.dtype == np.uint8:
        return (samples.astype(np.float32) - 128.0) / 128.0
    if np.issubdtype(samples.dtype, np.integer):
        return samples.astype(np.float32) / float(np.iinfo(samples.dtype).max + 1)
    return np.clip(samples.astype(np.float32), -1.0, 1.0)


def to_mono_16k(samples: np.ndarray, rate: int) -> np.ndarray:
    """Average the channels and resample to 16 kHz with a proper low-pass (float32 in [-1, 1])."""
    mono = samples.mean(axis=1) if samples.ndim == 2 else samples
    if rate != TARGET_RATE:
        common = math.gcd(int(rate), TARGET_RATE)
        mono = resample_poly(mono, TARGET_RATE // common, int(rate) // common)
    return np.asarray(mono, dtype=np.float32)


def to_int16(samples: np.ndarray) -> np.ndarray:
    """Float samples in [-1, 1] -> 16-bit PCM, the recognizers' input."""
    return (np.clip(samples, -1.0, 1.0) * 32767.0).astype(np.int16)


def load_speech(path: str | Path) -> np.ndarray:
    """A WAV file as 16 kHz mono int16 samples, ready for any :class:`~servicebot.hri.speech_in.Recognizer`."""
    samples, rate = read_wav(path)
    return to_int16(to_mono_16k(samples, rate))


def write_wav(path: str | Path, samples: np.ndarray, rate: int = TARGET_RATE) -> Path:
    """Write mono int16 (or float in [-1, 1]) samples as a PCM WAV file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    samples = np.asarray(samples)
    if not np.issubdtype(samples.dtype, np.integer):
        samples = to_int16(samples)
    wavfile.write(path, rate, samples.astype(np.int16))
    return path


def add_noise(samples: np.ndarray, snr_db: float, rng: np.random.Generator) -> np.ndarray:
    """Add white Gaussian noise at a signal-to-noise ratio (dB) measured over the whole signal."""
    x = samples.astype(np.float64)
    power = float(np.mean(x**2)) or 1.0
    noise = rng.normal(0.0, math.sqrt(power / 10 ** (snr_db / 10)), size=x.shape)
    y = x + noise
    if np.issubdtype(samples.dtype, np.integer):
        info = np.iinfo(samples.dtype)
        return np.clip(np.round(y), info.min, info.max).astype(samples.dtype)
    return y.astype(samples.dtype)
