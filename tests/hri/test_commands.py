"""The command language: every form, case and punctuation, rejections, grammars from the house names."""
import pytest

from servicebot.hri.commands import CommandLanguage, Intent, confirmation, confirmation_from_gesture, describe
from servicebot.hri.grammar import command_jsgf, command_phrases, ipa_to_arpabet, pronounce
from servicebot.house import load_house


@pytest.fixture(scope="module")
def language():
    return CommandLanguage.from_house(load_house())


@pytest.mark.parametrize("text, expected", [
    ("robot take the drink to the kitchen", ("take", "drink", "kitchen")),
    ("take the apple to the living room", ("take", "apple", "living room")),
    ("bring me the pringles", ("bring", "pringles", None)),
    ("bring the drink to the desk", ("bring", "drink", "desk")),
    ("go to the entrance", ("go", None, "entrance")),
    ("find the apple", ("find", "apple", None)),
    ("stop", ("stop", None, None)),
    ("Robot, take the DRINK to the living-room!", ("take", "drink", "living room")),
    ("  GO TO THE   Living Room.  ", ("go", None, "living room")),
    ("Stop!", ("stop", None, None)),
    ("robot stop", ("stop", None, None)),
    ("find pringles?", ("find", "pringles", None)),
    ("go to home", ("go", None, "home")),
])
def test_every_form_case_and_punctuation(language, text, expected):
    assert language.parse(text) == Intent(*expected)


@pytest.mark.parametrize("text", [
    "", "   ", "!!!", "robot", "take the drink", "take the sofa to the kitchen", "go to the garage",
    "bring me the kitchen", "find the living room", "stop it now", "please dance",
    "robot take the drink to the kitchen and stop", "go to the living", "drink",
])
def test_anything_else_is_not_understood(language, text):
    assert language.parse(text) is None


def test_odd_input_never_raises(language):
    assert language.parse(None) is None
    assert language.parse(12) is None
    assert language.parse("ÄÖÜ 東京 \x00") is None


def test_new_names_need_no_code():
    language = CommandLanguage(["coffee mug", "remote"], ["dining hall", "garage"])
    assert language.parse("take the coffee mug to the dining hall") == Intent("take", "coffee mug", "dining hall")
    assert language.parse("go to the garage") == Intent("go", None, "garage")
    assert language.parse("take the drink to the kitchen") is None
    jsgf = command_jsgf(language)
    assert "coffee mug" in jsgf and "dining hall" in jsgf


def test_every_generated_sentence_parses_back(language):
    phrases = command_phrases(language)
    assert phrases[-1] == "[unk]"
    assert all(language.parse(p) is not None for p in phrases[:-1])
    # 3 objects x 7 locations, and every form present once per name combination
    canonical = language.canonical_sentences()
    assert sum(1 for s in canonical if s.startswith("robot take")) == 21
    assert "bring me the pringles" in canonical and "stop" in canonical


def test_jsgf_lists_the_house_names(language):
    jsgf = command_jsgf(language)
    assert jsgf.startswith("#JSGF V1.0;")
    assert "<object> = apple | drink | pringles;" in jsgf
    assert "living room" in jsgf and "public <command>" in jsgf


def test_missing_word_pronunciation_from_espeak():
    assert pronounce("pringles") == "P R IH NG G AH L Z"
    assert ipa_to_arpabet("kˈɪtʃən") == "K IH CH AH N"


def test_confirmation_words_and_gestures(language):
    assert confirmation("Yes!") is True
    assert confirmation("yeah, that's right") is True
    assert confirmation("No.") is False
    assert confirmation("nope") is False
    assert confirmation("maybe") is None
    assert confirmation("yes no") is None
    assert confirmation_from_gesture("thumbs_up") is True
    assert confirmation_from_gesture("thumbs_down") is False
    assert confirmation_from_gesture("victory") is None
    assert describe(language.parse("bring me the apple")) == "You want me to bring you the apple. Is that right?"
    assert describe(language.parse("take the drink to the desk")) == \
        "You want me to take the drink to the desk. Is that right?"


def test_cli_parse_json(capsys):
    from servicebot.cli import main
    assert main(["parse", "Bring the drink to the shelf.", "--json"]) == 0
    assert capsys.readouterr().out.strip() == '{"action": "bring", "object": "drink", "location": "shelf"}'
    assert main(["parse", "make me a sandwich", "--json"]) == 0
    assert capsys.readouterr().out.strip() == "null"
