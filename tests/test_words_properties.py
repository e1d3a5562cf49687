"""Properties of quoted words: random strings of words, numbers, punctuation and junk give
a plan or diagnostics (each pointing inside the script), never another exception; valid
words always plan on the 10 ms grid with every phone carrying its word."""

from __future__ import annotations

from fractions import Fraction
from unittest import mock

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lipscript.language.words as words_module
from lipscript.errors import ScriptError
from lipscript.language import parse
from lipscript.timeline import plan

FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

DICTIONARY_WORDS = ("the a of to and in is it you that he was for on are with as I his they "
                    "be at one have this from or had by hot word but what some we can out "
                    "other were all there when up use your how said an each she which do "
                    "their time if will way about many then them write would like so these "
                    "her long make thing see him two has look more day could go come did "
                    "number sound no most people my over know water than call first who may "
                    "down side been now find any new work part take get place made live "
                    "where after back little only round man year came show every good me "
                    "give our under name very through just form sentence great think say "
                    "help low line differ turn cause much mean before move right boy old "
                    "too same tell does set three want air well also play small end put "
                    "don't it's o'clock rock'n'roll well-known mama papa bob mom").split()

words = st.one_of(
    st.sampled_from(DICTIONARY_WORDS),
    st.sampled_from(DICTIONARY_WORDS).map(str.upper),
    st.sampled_from(DICTIONARY_WORDS).map(str.capitalize),
    st.integers(min_value=0, max_value=10**7).map(str),
    st.integers(min_value=1, max_value=999).map(lambda n: f"{n:,}.5"),
    st.sampled_from(["1st", "2nd", "3rd", "11th", "2st", "$5", "$5.50", "50%", "1990", "-3",
                     "Dr.", "Mrs.", "etc.", "U.S.", "e.g.", "&", "%", "+", "NASA", "XQZ"]),
    st.text(alphabet=st.characters(blacklist_characters='"\n\r', blacklist_categories=("Cs",)),
            min_size=1, max_size=6),
    st.text(alphabet="abcdefghijklmnopqrstuvwxyz", min_size=1, max_size=10),
)
suffixes = st.sampled_from(["", "", "", "(2)", "(3)", "(0)", "(0.3)", "(300ms)", "(2)(0.2)",
                            "(-1)", "(x)", "(", "()"])
punctuation = st.sampled_from(["", "", ",", ".", "?", "!", "...", " -", ";", ":", "?!"])


@st.composite
def strings(draw):
    parts = []
    for _ in range(draw(st.integers(min_value=0, max_value=6))):
        parts.append(draw(words) + draw(suffixes) + draw(punctuation))
    duration = draw(st.sampled_from(["", "", "(1.5)", "(0.01)", "(300ms)", "(-2)"]))
    return '"' + " ".join(parts) + '"' + duration


@st.composite
def scripts(draw):
    header = draw(st.sampled_from(["", "@rate 1.3\n", "@rate 150wpm\n", "@fps 25\n",
                                   "@pron glorp = G L AO1 R P\n", "@rate 9\n"]))
    items = []
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        items.append(draw(st.one_of(strings(), st.sampled_from(["_(0.2)", "l", "p", "|", "a~"]))))
    return header + " ".join(items) + "\n"


def _plan_or_diagnostics(text: str) -> None:
    lines = text.split("\n")
    try:
        timeline = plan(parse(text, filename="p.lips"))
    except ScriptError as error:
        assert error.diagnostics
        for diagnostic in error.diagnostics:
            rendered = diagnostic.render()
            assert rendered.startswith("p.lips")
            if diagnostic.span is not None:
                assert 1 <= diagnostic.span.line <= len(lines)
                assert 1 <= diagnostic.span.column <= len(lines[diagnostic.span.line - 1]) + 1
        return
    assert timeline.frame_count >= 1
    for keyframe in timeline.keyframes:
        assert keyframe.duration is None or keyframe.duration > 0


class _NoGuess:
    pass


@FAST
@given(scripts())
def test_random_words_give_a_plan_or_diagnostics_without_the_fallback(text):
    with mock.patch.object(words_module, "letter_to_sound", lambda: None):
        _plan_or_diagnostics(text)


@FAST
@given(scripts())
def test_random_words_give_a_plan_or_diagnostics_with_the_fallback(text):
    _plan_or_diagnostics(text)


@FAST
@given(st.lists(st.sampled_from(DICTIONARY_WORDS[:120]), min_size=1, max_size=12),
       st.lists(punctuation, min_size=12, max_size=12))
def test_dictionary_words_always_plan_on_the_grid_with_their_words(chosen, marks):
    text = " ".join(w + m for w, m in zip(chosen, marks))
    timeline = plan(parse(f'"{text}"', filename="p.lips"))
    assert timeline.frame_period is not None and timeline.frame_period >= Fraction(1, 100)
    spoken = [k for k in timeline.keyframes if k.phoneme != "_"]
    assert all(k.word is not None for k in spoken)
    # Words appear in the written order, each once.
    order = []
    for k in spoken:
        if not order or order[-1] != (k.word_index, k.word):
            order.append((k.word_index, k.word))
    assert [w for _, w in order] == chosen
