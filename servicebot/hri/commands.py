"""The command language: typed or recognized text -> an intent the robot can act on.

The language is the course's ("robot take the <object> to the <location>") plus a few forms a user of a
service robot expects. It is *generated* from the house's object and location names, so a new object or
location in the house file needs no code: the same :class:`CommandLanguage` builds the parser here and
the speech grammars in :mod:`servicebot.hri.grammar`.

Forms (``[robot]`` may open any of them, ``the`` may be left out)::

    robot take the <object> to the <location>     -> take,  object, location
    take the <object> to the <location>           -> take,  object, location
    bring me the <object>                         -> bring, object, None
    bring the <object> to the <location>          -> bring, object, location
    go to the <location>                          -> go,    None,   location
    find the <object>                             -> find,  object, None
    stop                                          -> stop,  None,   None

Matching is on normalized text: lower case, every run of punctuation or white space turned into one
space, so "Robot, take the DRINK to the living-room!" is the first form. Anything else is *not
understood*: :func:`CommandLanguage.parse` returns ``None`` and never raises, so the robot can answer
"sorry, I did not understand" by voice.

Confirmation: the robot repeats what it understood (:func:`describe`) and accepts yes / no
(:func:`confirmation`), or a thumbs up / thumbs down gesture (:func:`confirmation_from_gesture`).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from servicebot.house import House

ACTIONS = ("take", "bring", "go", "find", "stop")

#: Slot markers inside a form's words.
OBJECT = "<object>"
LOCATION = "<location>"

#: Each form: its words (a trailing "?" marks an optional word) and the action it means.
FORMS: tuple[tuple[tuple[str, ...], str], ...] = (
    (("robot?", "take", "the?", OBJECT, "to", "the?", LOCATION), "take"),
    (("robot?", "bring", "me", "the?", OBJECT), "bring"),
    (("robot?", "bring", "the?", OBJECT, "to", "the?", LOCATION), "bring"),
    (("robot?", "go", "to", "the?", LOCATION), "go"),
    (("robot?", "find", "the?", OBJECT), "find"),
    (("robot?", "stop"), "stop"),
)

YES_WORDS = ("yes", "yeah", "yep", "sure", "correct", "right", "affirmative", "okay", "ok")
NO_WORDS = ("no", "nope", "wrong", "negative", "cancel")

_NOT_WORD = re.compile(r"[\W_]+", re.UNICODE)


def normalize(text: str) -> str:
    """Lower case, punctuation and runs of white space -> one space, trimmed."""
    return _NOT_WORD.sub(" ", str(text).lower()).strip()


@dataclass(frozen=True)
class Intent:
    """What the user asked for. ``object`` / ``location`` are house names, or None when the form has none."""

    action: str
    object: str | None = None
    location: str | None = None

    def as_dict(self) -> dict:
        return {"action": self.action, "object": self.object, "location": self.location}


class CommandLanguage:
    """The command forms instantiated with one house's object and location names."""

    def __init__(self, objects: list[str], locations: list[str]):
        self.objects = sorted({normalize(o) for o in objects if normalize(o)})
        self.locations = sorted({normalize(loc) for loc in locations if normalize(loc)})
        if not self.objects or not self.locations:
            raise ValueError("a command language needs at least one object and one location name")
        # Longest names first so that "living room" wins over a location called "living".
        names = {OBJECT: self.objects, LOCATION: self.locations}
        self._patterns = [(re.compile(self._regex(words, names)), action) for words, action in FORMS]

    @classmethod
    def from_house(cls, house: "House") -> "CommandLanguage":
        return cls(house.object_names(), house.location_names())

    @staticmethod
    def _regex(words: tuple[str, ...], names: dict[str, list[str]]) -> str:
        parts = []
        for word in words:
            if word in names:
                group = "object" if word == OBJECT else "location"
                alternatives = "|".join(re.escape(n) for n in sorted(names[word], key=len, reverse=True))
                parts.append(f"(?P<{group}>{alternatives}) ")
            elif word.endswith("?"):
                parts.append(f"(?:{re.escape(word[:-1])} )?")
            else:
                parts.append(f"{re.escape(word)} ")
        return "^" + "".join(parts) + "$"

    def parse(self, text: str) -> Intent | None:
        """The intent of ``text``, or None when it is not one of the forms. Never raises."""
        try:
            line = normalize(text) + " "
        except Exception:  # noqa: BLE001 - "not understood" is the answer to any odd input
            return None
        for pattern, action in self._patterns:
            match = pattern.match(line)
            if match:
                groups = match.groupdict()
                return Intent(action, groups.get("object"), groups.get("location"))
        return None

    def sentences(self) -> list[str]:
        """Every sentence of the language in its canonical form (optional words said), for vosk and tests."""
        out = []
        for words, _ in FORMS:
            out.extend(self._expand([w.rstrip("?") for w in words]))
        return out

    def canonical_sentences(self) -> list[str]:
        """Sentences with the optional words as a person would say them: "the" said, "robot" only in take."""
        out = []
        for words, action in FORMS:
            kept = [w[:-1] if w == "the?" or (w == "robot?" and action == "take") else w
                    for w in words if not (w == "robot?" and action != "take")]
            out.extend(self._expand(kept))
        return out

    def _expand(self, words: list[str]) -> list[str]:
        sentences = [""]
        for word in words:
            fills = self.objects if word == OBJECT else self.locations if word == LOCATION else [word]
            sentences = [f"{s} {f}".strip() for s in sentences for f in fills]
        return sentences

    def words(self) -> list[str]:
        """Every word the language uses (commands, names, yes/no), sorted."""
        vocabulary = {w.rstrip("?") for words, _ in FORMS for w in words if w not in (OBJECT, LOCATION)}
        for name in self.objects + self.locations:
            vocabulary.update(name.split())
        vocabulary.update(YES_WORDS + NO_WORDS)
        return sorted(vocabulary)


def describe(intent: Intent) -> str:
    """What the robot says back to confirm: "You want me to take the drink to the kitchen. Is that right?"."""
    if intent.action == "stop":
        return "You want me to stop. Is that right?"
    if intent.action == "go":
        what = f"go to the {intent.location}"
    elif intent.action == "find":
        what = f"find the {intent.object}"
    elif intent.action == "bring" and intent.location is None:
        what = f"bring you the {intent.object}"
    else:
        what = f"{intent.action} the {intent.object} to the {intent.location}"
    return f"You want me to {what}. Is that right?"


def confirmation(text: str) -> bool | None:
    """True for a yes, False for a no, None when the answer is neither (or both)."""
    words = set(normalize(text).split())
    said_yes, said_no = bool(words & set(YES_WORDS)), bool(words & set(NO_WORDS))
    if said_yes == said_no:
        return None
    return said_yes


def confirmation_from_gesture(gesture: str) -> bool | None:
    """A thumbs up confirms, a thumbs down refuses, any other gesture says nothing."""
    return {"thumbs_up": True, "thumbs_down": False}.get(gesture)
