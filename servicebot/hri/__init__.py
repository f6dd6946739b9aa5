"""Human-robot interaction: speak, listen, understand commands, recognize gestures.

Each capability sits behind a small interface with named backends:

* :mod:`.speech_out` - :class:`~.speech_out.EspeakSpeaker` (pyttsx3 + espeak-ng): a queue and a worker,
  every utterance written as WAV into the run folder and logged as text.
* :mod:`.speech_in` - recognizers ``pocketsphinx`` (default, bundled en-us model) and ``vosk`` (a model
  folder), both restricted by a grammar generated from the house; microphone with voice-activity
  detection, muted while the robot speaks.
* :mod:`.commands` - the command language (from the house's names) and its parser into intents, plus
  yes / no confirmation; :mod:`.grammar` turns the same language into JSGF and vosk phrase lists.
* :mod:`.gestures` - MediaPipe hands and pose -> thumbs up/down, open palm, fist, pointing, victory.
* :mod:`.audio` - WAV files of any rate and channel count -> 16 kHz mono.

Submodules are imported on use so that ``import servicebot.hri`` stays light (mediapipe, pocketsphinx
and vosk load only when a recognizer is made).
"""
from servicebot.hri.commands import CommandLanguage, Intent, confirmation, confirmation_from_gesture, describe

__all__ = ["CommandLanguage", "Intent", "confirmation", "confirmation_from_gesture", "describe"]
