"""Speech grammars generated from the command language (and so from the house file).

A recognizer restricted to the sentences the robot understands is far more accurate than free
dictation: it only has to choose among a few hundred sentences. Two forms are produced from one
:class:`~servicebot.hri.commands.CommandLanguage`:

* JSGF for pocketsphinx: the forms as rules, with ``<object>`` and ``<location>`` as alternatives of the
  house names and the optional words in ``[ ]``. Every grammar word must be in the decoder's
  pronunciation dictionary or the grammar fails to load, so :func:`missing_pronunciations` finds the
  words the dictionary lacks (e.g. "pringles") and :func:`pronounce` makes an ARPAbet pronunciation
  for each from espeak-ng's phonemes (``espeak-ng --ipa``), mapped symbol by symbol.
* A phrase list for vosk: every sentence, plus ``[unk]`` so that out-of-grammar speech lands on
  "unknown" instead of being forced onto the nearest command.
"""
from __future__ import annotations

import json
import shutil
import subprocess

from servicebot.hri.commands import FORMS, LOCATION, NO_WORDS, OBJECT, YES_WORDS, CommandLanguage

#: espeak-ng's IPA symbols -> CMU ARPAbet phones (pocketsphinx's en-us phone set). Longest match first.
IPA_TO_ARPABET = {
    "tʃ": "CH", "dʒ": "JH", "aɪ": "AY", "aʊ": "AW", "eɪ": "EY", "oʊ": "OW", "ɔɪ": "OY", "əʊ": "OW",
    "ɪə": "IH R", "eə": "EH R", "ʊə": "UH R", "ɑːɹ": "AA R", "ɔːɹ": "AO R", "ɜːɹ": "ER", "ɚ": "ER",
    "ɝ": "ER", "ɜː": "ER", "ɜ": "ER", "iː": "IY", "i": "IY", "uː": "UW", "u": "UW", "ɑː": "AA", "ɑ": "AA",
    "ɒ": "AA", "ɔː": "AO", "ɔ": "AO", "æ": "AE", "ʌ": "AH", "ə": "AH", "ɐ": "AH", "ᵻ": "IH", "ɪ": "IH",
    "ɛ": "EH", "e": "EH", "ʊ": "UH", "o": "OW", "a": "AA",
    "p": "P", "b": "B", "t": "T", "d": "D", "k": "K", "ɡ": "G", "g": "G", "f": "F", "v": "V", "θ": "TH",
    "ð": "DH", "s": "S", "z": "Z", "ʃ": "SH", "ʒ": "ZH", "h": "HH", "m": "M", "n": "N", "ŋ": "NG",
    "l": "L", "ɫ": "L", "ɹ": "R", "r": "R", "ɾ": "T", "j": "Y", "w": "W", "ʔ": "T", "x": "HH",
}
#: Marks espeak-ng puts in IPA that are not phones (stress, length, syllable and tie marks).
IPA_IGNORED = set("ˈˌː.‿͡ \n-")


def ipa_to_arpabet(ipa: str) -> str:
    """Map an IPA string (as espeak-ng writes it) to space-separated ARPAbet phones."""
    phones, i = [], 0
    while i < len(ipa):
        if ipa[i] in IPA_IGNORED:
            i += 1
            continue
        for size in (3, 2, 1):
            symbol = ipa[i:i + size].replace("ː", "ː")
            if symbol in IPA_TO_ARPABET:
                phones.append(IPA_TO_ARPABET[symbol])
                i += size
                break
        else:
            i += 1  # an unknown symbol (a rare diacritic): skip it rather than fail the whole word
    return " ".join(phones)


def pronounce(word: str, voice: str = "en-us") -> str:
    """An ARPAbet pronunciation of ``word`` from espeak-ng's letter-to-sound rules."""
    espeak = shutil.which("espeak-ng")
    if espeak is None:
        raise RuntimeError("espeak-ng is not installed (bin/servicebot installs it: apt-get install espeak-ng)")
    ipa = subprocess.run([espeak, "-q", "--ipa", "-v", voice, word], capture_output=True, text=True,
                         check=True, timeout=10).stdout.strip()
    phones = ipa_to_arpabet(ipa)
    if not phones:
        raise RuntimeError(f"espeak-ng gave no phonemes for '{word}' (IPA '{ipa}')")
    return phones


def missing_pronunciations(words: list[str], known: callable) -> dict[str, str]:
    """Pronunciations for the ``words`` the dictionary lacks; ``known(word)`` says whether it has one."""
    return {w: pronounce(w) for w in words if not known(w)}


def _jsgf_words(words: tuple[str, ...]) -> str:
    out = []
    for word in words:
        if word == OBJECT:
            out.append("<object>")
        elif word == LOCATION:
            out.append("<location>")
        elif word.endswith("?"):
            out.append(f"[{word[:-1]}]")
        else:
            out.append(word)
    return " ".join(out)


def command_jsgf(language: CommandLanguage, name: str = "servicebot") -> str:
    """The command language as a JSGF grammar whose public rule is ``<command>``."""
    forms = "\n    | ".join(f"( {_jsgf_words(words)} )" for words, _ in FORMS)
    return (f"#JSGF V1.0;\ngrammar {name};\n"
            f"<object> = {' | '.join(language.objects)};\n"
            f"<location> = {' | '.join(language.locations)};\n"
            f"public <command> = {forms};\n")


def confirmation_jsgf(name: str = "confirmation") -> str:
    """A grammar of the yes / no words, for the confirmation question."""
    return (f"#JSGF V1.0;\ngrammar {name};\n"
            f"public <answer> = {' | '.join(YES_WORDS + NO_WORDS)};\n")


def command_phrases(language: CommandLanguage) -> list[str]:
    """Every sentence (optional words said and left out) plus "[unk]": a vosk grammar."""
    sentences = set()
    for words, _ in FORMS:
        variants = [[]]
        for word in words:
            if word.endswith("?"):
                variants = [v + alt for v in variants for alt in ([], [word[:-1]])]
            else:
                variants = [v + [word] for v in variants]
        for variant in variants:
            sentences.update(language._expand(variant))
    return sorted(sentences) + ["[unk]"]


def vosk_grammar(phrases: list[str]) -> str:
    """A phrase list as the JSON string ``vosk.KaldiRecognizer`` takes as its grammar."""
    return json.dumps(list(phrases), ensure_ascii=False)
