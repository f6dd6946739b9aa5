"""WAV loading: any rate and channel count to 16 kHz mono with a low-pass; one clear error per bad file."""
import numpy as np
import pytest
from scipy.io import wavfile

from servicebot.errors import UserError
from servicebot.hri.audio import add_noise, load_speech, read_wav, to_mono_16k


def _tone(rate, seconds=0.5, freq=440.0, channels=1):
    t = np.arange(int(rate * seconds)) / rate
    x = 0.5 * np.sin(2 * np.pi * freq * t)
    return np.stack([x] * channels, axis=1) if channels > 1 else x


def _peak_frequency(x, rate=16000):
    spectrum = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    return np.fft.rfftfreq(len(x), 1 / rate)[np.argmax(spectrum)]


@pytest.mark.parametrize("rate, channels, dtype", [(8000, 1, np.int16), (22050, 1, np.int16),
                                                   (44100, 2, np.int16), (48000, 2, np.float32),
                                                   (16000, 1, np.int32)])
def test_any_rate_and_channels_become_16k_mono(tmp_path, rate, channels, dtype):
    x = _tone(rate, channels=channels)
    data = (x * 32767).astype(dtype) if dtype == np.int16 else (
        (x * 2**31 * 0.99).astype(dtype) if dtype == np.int32 else x.astype(dtype))
    wavfile.write(tmp_path / "a.wav", rate, data)
    y = load_speech(tmp_path / "a.wav")
    assert y.dtype == np.int16 and y.ndim == 1
    assert abs(len(y) - 8000) <= 2
    assert abs(_peak_frequency(y.astype(float)) - 440.0) < 5.0
    assert 0.4 * 32767 < np.abs(y).max() < 0.6 * 32767


def test_resampling_filters_what_would_alias():
    # A 7 kHz tone at 48 kHz is kept (below 8 kHz), a 11 kHz one must be filtered, not folded to 5 kHz.
    kept = to_mono_16k(_tone(48000, freq=7000.0), 48000)
    removed = to_mono_16k(_tone(48000, freq=11000.0), 48000)
    assert np.sqrt(np.mean(kept[200:-200] ** 2)) > 0.3
    assert np.sqrt(np.mean(removed[200:-200] ** 2)) < 0.01


def test_noise_at_snr_is_seeded():
    x = (_tone(16000) * 32767).astype(np.int16)
    a, b = add_noise(x, 10, np.random.default_rng(3)), add_noise(x, 10, np.random.default_rng(3))
    assert np.array_equal(a, b)
    noise = a.astype(float) - x
    snr = 10 * np.log10(np.mean(x.astype(float) ** 2) / np.mean(noise**2))
    assert abs(snr - 10) < 0.5


def test_broken_empty_and_missing_files_give_one_clear_error(tmp_path):
    empty = tmp_path / "empty.wav"
    empty.write_bytes(b"")
    with pytest.raises(UserError, match="empty"):
        read_wav(empty)
    text = tmp_path / "notes.wav"
    text.write_text("this is not audio")
    with pytest.raises(UserError, match="not a WAV file"):
        read_wav(text)
    good = tmp_path / "good.wav"
    wavfile.write(good, 16000, (_tone(16000) * 32767).astype(np.int16))
    broken = tmp_path / "broken.wav"
    broken.write_bytes(good.read_bytes()[:30])  # header cut in the middle
    with pytest.raises(UserError, match="broken.wav"):
        read_wav(broken)
    no_samples = tmp_path / "silent.wav"
    wavfile.write(no_samples, 16000, np.zeros(0, np.int16))
    with pytest.raises(UserError, match="no samples"):
        read_wav(no_samples)
    with pytest.raises(UserError, match="no such audio file"):
        read_wav(tmp_path / "missing.wav")


def test_cli_listen_reports_a_broken_file_on_one_line(tmp_path, capsys):
    from servicebot.cli import main
    broken = tmp_path / "broken.wav"
    broken.write_bytes(b"RIFF\x10\x00\x00\x00WAVEfmt ")
    assert main(["listen", "--wav", str(broken)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "broken.wav" in err and "Traceback" not in err
