"""Speech from text: espeak-ng's synthesiser, its audio and the times of its words and
phonemes.

espeak-ng (its C library through ctypes, loaded as for letter to sound, :mod:`.lts`: the
``espeakng-loader`` wheel of the optional extra ``lipscript[speech]``, or the system's
``libespeak-ng``) runs synchronously: :func:`synthesize` returns when the whole text is
spoken, with the audio (mono, 16-bit, at the library's rate, 22.05 kHz) and the event
stream the synthesiser reports while it speaks: a WORD event where each word starts (its
position in the text) and a PHONEME event where each phoneme starts, in milliseconds of the
audio, named in IPA. The phonemes are mapped to ARPAbet by the letter-to-sound table
(``data/ipa_arpabet.yaml``); an unnamed phoneme is a pause.

:class:`Speech` is what comes back: the audio, the words, and the phones in time order,
each phone ending where the next begins (the last at the end of the audio). Nothing here
knows about scripts: :mod:`lipscript.talk` makes one.

Like the letter-to-sound guesser, the synthesiser is one object with a ``name`` and a
``synthesize(text, voice, rate)`` method, so tests and other engines can stand in for it.
"""

from __future__ import annotations

import ctypes
import re
from dataclasses import dataclass

import numpy as np

from ..errors import LipscriptError
from ..options import SPEECH_DEFAULT_VOICE, SPEECH_DEFAULT_WPM, SPEECH_MAX_WPM, SPEECH_MIN_WPM
from .arpabet import Phone
from .lts import INSTALL_HINT, VOICE, GuessError, ipa_to_arpabet, letter_to_sound

#: espeak-ng's constants (speak_lib.h).
_EVENT_LIST_TERMINATED, _EVENT_WORD, _EVENT_END, _EVENT_PHONEME = 0, 1, 5, 7
_POS_CHARACTER, _CHARS_UTF8 = 1, 1
_PARAMETER_RATE = 1
#: espeak-ng's speaking rates, words per minute, and the default voice (lipscript.options).
MIN_WPM, MAX_WPM, DEFAULT_WPM = SPEECH_MIN_WPM, SPEECH_MAX_WPM, SPEECH_DEFAULT_WPM
DEFAULT_VOICE = SPEECH_DEFAULT_VOICE


class SynthError(LipscriptError):
    """espeak-ng is missing, has no such voice, or spoke a phoneme lipscript cannot name."""


class _NoVoice(Exception):
    """espeak-ng refused the voice (reported once the lock is released)."""


class _EventId(ctypes.Union):
    _fields_ = [("number", ctypes.c_int), ("name", ctypes.c_char_p),
                ("string", ctypes.c_char * 8)]


class _Event(ctypes.Structure):
    """espeak_EVENT."""

    _fields_ = [("type", ctypes.c_int), ("unique_identifier", ctypes.c_uint),
                ("text_position", ctypes.c_int), ("length", ctypes.c_int),
                ("audio_position", ctypes.c_int), ("sample", ctypes.c_int),
                ("user_data", ctypes.c_void_p), ("id", _EventId)]


class _Voice(ctypes.Structure):
    """espeak_VOICE."""

    _fields_ = [("name", ctypes.c_char_p), ("languages", ctypes.c_char_p),
                ("identifier", ctypes.c_char_p), ("gender", ctypes.c_ubyte),
                ("age", ctypes.c_ubyte), ("variant", ctypes.c_ubyte), ("xx1", ctypes.c_ubyte),
                ("score", ctypes.c_int), ("spare", ctypes.c_void_p)]


_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int,
                             ctypes.POINTER(_Event))


@dataclass(frozen=True)
class SpokenWord:
    """A word as spoken: ``text`` as written in the input, ``start`` and ``end`` (s): its
    first phone's start and its last phone's end."""

    text: str
    start: float
    end: float


@dataclass(frozen=True)
class SpokenPhone:
    """A phone as spoken: ``phone`` (ARPAbet), None for a pause; ``ipa`` espeak-ng's name;
    ``start`` and ``end`` (s); ``word`` the index of its word in :attr:`Speech.words`
    (None for a pause)."""

    phone: Phone | None
    ipa: str
    start: float
    end: float
    word: int | None


@dataclass(frozen=True)
class Speech:
    """Synthesised speech: ``samples`` (n,) int16 mono at ``sample_rate`` Hz, ``words`` and
    ``phones`` in time order (phones tile [first phone's start, end of audio]), the
    ``voice`` and ``rate`` (words per minute) it was spoken with, and the ``text``."""

    samples: np.ndarray
    sample_rate: int
    words: tuple[SpokenWord, ...]
    phones: tuple[SpokenPhone, ...]
    voice: str
    rate: int
    text: str = ""

    @property
    def duration(self) -> float:
        return len(self.samples) / self.sample_rate


@dataclass(frozen=True)
class _RawEvent:
    type: int
    ms: int
    text_position: int
    length: int
    name: str


class Synthesizer:
    """espeak-ng's synthesiser, sharing the letter-to-sound guesser's library (one
    initialisation per process) and its lock."""

    name = "espeak-ng"

    def __init__(self, engine):
        self._engine = engine
        lib = engine._lib
        lib.espeak_SetSynthCallback.argtypes = [_CALLBACK]
        lib.espeak_SetSynthCallback.restype = None
        lib.espeak_Synth.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_uint,
                                     ctypes.c_int, ctypes.c_uint, ctypes.c_uint,
                                     ctypes.c_void_p, ctypes.c_void_p]
        lib.espeak_Synth.restype = ctypes.c_int
        lib.espeak_SetParameter.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int]
        lib.espeak_SetParameter.restype = ctypes.c_int
        lib.espeak_SetVoiceByProperties.argtypes = [ctypes.POINTER(_Voice)]
        lib.espeak_SetVoiceByProperties.restype = ctypes.c_int
        lib.espeak_ListVoices.argtypes = [ctypes.c_void_p]
        lib.espeak_ListVoices.restype = ctypes.POINTER(ctypes.POINTER(_Voice))
        self._lib = lib
        self.sample_rate = engine.sample_rate

    def _pronounce(self, word: str):
        """The phones espeak-ng's rules give ``word`` alone (None when they do not map)."""
        try:
            return ipa_to_arpabet(self._engine.ipa(word))
        except GuessError:
            return None

    def _set_voice(self, voice: str, languages) -> bool:
        """Choose ``voice`` by its name (``en-us``, ``en-us+f3``), else by its language
        (``en-gb``, whose voice is named "English (Great Britain)") when it is one of
        ``languages`` exactly."""
        if self._lib.espeak_SetVoiceByName(voice.encode("utf-8")) == 0:
            return True
        if voice.lower() not in languages:
            return False
        wanted = _Voice(None, voice.encode("utf-8"), None, 0, 0, 0, 0, 0, None)
        return self._lib.espeak_SetVoiceByProperties(ctypes.byref(wanted)) == 0

    def voices(self) -> list[str]:
        """The names espeak-ng's voices are chosen by (``en-us``, ``en-gb``, ...)."""
        with self._engine._lock:
            listing = self._lib.espeak_ListVoices(None)
            names, index = [], 0
            while listing[index]:
                voice = listing[index].contents
                names.append(voice.name.decode("utf-8", "replace"))
                if voice.languages:
                    names.append(voice.languages[1:].split(b"\0")[0].decode("utf-8", "replace"))
                index += 1
        return sorted(set(n for n in names if n))

    def synthesize(self, text: str, voice: str = DEFAULT_VOICE, rate: int = DEFAULT_WPM,
                   keep_unmapped: bool = False) -> Speech:
        """Speak ``text`` with ``voice`` (an espeak-ng voice name, a variant after ``+``:
        ``en-us+f3``) at ``rate`` words per minute. ``keep_unmapped``: a phoneme with no
        script phone is kept by its IPA name (``phone`` None, ``word`` set) instead of
        being an error (the warp aligner times espeak-ng's own phones, any language's)."""
        if not text.strip():
            raise SynthError("error: there is no text to speak")
        if not MIN_WPM <= rate <= MAX_WPM:
            raise SynthError(f"error: rate {rate} words per minute is outside espeak-ng's "
                             f"{MIN_WPM} to {MAX_WPM}")
        chunks: list[np.ndarray] = []
        events: list[_RawEvent] = []

        def collect(wav, count, event_pointer):
            if count > 0:
                chunks.append(np.ctypeslib.as_array(wav, (count,)).copy())
            index = 0
            while event_pointer[index].type != _EVENT_LIST_TERMINATED:
                event = event_pointer[index]
                name = ""
                if event.type == _EVENT_PHONEME:
                    name = bytes(event.id.string).split(b"\0")[0].decode("utf-8", "replace")
                events.append(_RawEvent(event.type, event.audio_position,
                                        event.text_position, event.length, name))
                index += 1
            return 0

        callback = _CALLBACK(collect)  # kept alive until espeak_Synth returns
        data = text.encode("utf-8")
        buffer = ctypes.create_string_buffer(data)
        languages = {name.lower() for name in self.voices()}
        with self._engine._lock:
            try:
                if not self._set_voice(voice, languages):
                    status = None
                    raise _NoVoice
                self._lib.espeak_SetParameter(_PARAMETER_RATE, int(rate), 0)
                self._lib.espeak_SetSynthCallback(callback)
                status = self._lib.espeak_Synth(buffer, len(data) + 1, 0, _POS_CHARACTER, 0,
                                                _CHARS_UTF8, None, None)
            except _NoVoice:
                pass
            finally:
                # Letter to sound reads the same library: give it back its voice and rate.
                self._lib.espeak_SetVoiceByName(VOICE)
                self._lib.espeak_SetParameter(_PARAMETER_RATE, DEFAULT_WPM, 0)
        if status is None:
            raise SynthError(self._no_voice(voice))
        if status != 0:
            raise SynthError(f"error: espeak-ng could not speak the text (status {status})")
        samples = np.concatenate(chunks) if chunks else np.zeros(0, np.int16)
        if not len(samples):
            raise SynthError("error: espeak-ng spoke nothing: the text has no words")
        words, phones = speech_timing(events, text, len(samples) / self.sample_rate,
                                      keep_unmapped)
        if not keep_unmapped:  # its pronunciations are American English's
            phones = restore_clipped_endings(words, phones, self._pronounce)
        return Speech(samples.astype(np.int16), self.sample_rate, words, phones, voice,
                      int(rate), text)

    def _no_voice(self, voice: str) -> str:
        from ..diagnostics import closest_names

        known = self.voices()
        close = closest_names(voice, known, most=3, cutoff=0.6)
        hint = (f"did you mean {' or '.join(repr(c) for c in close)}? " if close else "")
        return (f"error: espeak-ng has no voice '{voice}'\n  hint: {hint}English voices "
                f"include {', '.join(v for v in known if v.startswith('en'))[:200]}; a "
                "variant follows '+' (en-us+f3)")


#: A word as written (what a WORD event's position points into).
_WRITTEN_WORD = re.compile(r"[^\W_](?:[\w'’.-]*[^\W_])?")


def _written_word(tokens, position: int) -> str:
    """The written word at or after character ``position`` (espeak-ng points the first word
    after a full stop at the stop itself; both spoken words of "42" point at "42")."""
    for start, end, word in tokens:
        if end > position:
            return word
    return tokens[-1][2] if tokens else ""


def speech_timing(events, text: str, total: float, keep_unmapped: bool = False):
    """(words, phones) of an espeak-ng event stream (:class:`_RawEvent` in stream order) for
    ``text``, whose audio lasts ``total`` s.

    A phoneme belongs to the latest WORD event before it in the stream, until a pause; it
    lasts until the next phoneme (the last until ``total``). A phoneme the IPA table maps to
    several ARPAbet phones is shared evenly between them; a phone that repeats the one
    before it in the same word is merged into it (espeak-ng writes /ɑːɹɹ/ and the like).
    """
    tokens = [(m.start(), m.end(), m.group()) for m in _WRITTEN_WORD.finditer(text)]
    starts = [e for e in events if e.type == _EVENT_PHONEME]
    word_texts: list[str] = []
    phone_word: list[int | None] = []
    current, named = None, False
    for event in events:
        if event.type == _EVENT_WORD:
            word_texts.append(_written_word(tokens, max(event.text_position - 1, 0)))
            current, named = len(word_texts) - 1, False
        elif event.type == _EVENT_PHONEME:
            # A pause ends the word, unless it comes before the word's first sound (the
            # German voice pauses after the first WORD event: "Über" would lose its word).
            if not event.name and named:
                current = None
            named = named or bool(event.name)
            phone_word.append(current if event.name else None)
    times = [e.ms / 1000 for e in starts] + [total]
    phones: list[SpokenPhone] = []
    unknown = []
    for index, event in enumerate(starts):
        start, end = times[index], max(times[index + 1], times[index])
        word = phone_word[index]
        if end <= start:
            continue
        if not event.name:
            phones.append(SpokenPhone(None, "", start, end, None))
            continue
        try:
            mapped = ipa_to_arpabet(event.name)
        except GuessError:
            if keep_unmapped:
                phones.append(SpokenPhone(None, event.name, start, end, word))
            else:
                unknown.append(event.name)
            continue
        step = (end - start) / len(mapped)
        for k, phone in enumerate(mapped):
            piece = SpokenPhone(phone, event.name, start + k * step, start + (k + 1) * step, word)
            previous = phones[-1] if phones else None
            if (previous is not None and previous.word == word and word is not None
                    and previous.phone is not None
                    and (previous.phone.symbol == phone.symbol
                         or (phone.symbol == "R" and previous.phone.symbol == "ER"))):
                phones[-1] = SpokenPhone(previous.phone, previous.ipa + event.name,
                                         previous.start, piece.end, word)
            else:
                phones.append(piece)
    if unknown:
        names = ", ".join(f"/{n}/" for n in dict.fromkeys(unknown))
        raise SynthError(f"error: espeak-ng spoke sounds with no ARPAbet equivalent: {names}\n"
                         "  hint: lipscript maps American English sounds "
                         "(lipscript/speech/data/ipa_arpabet.yaml); use an English voice")
    words = []
    for index, text_of_word in enumerate(word_texts):
        own = [p for p in phones if p.word == index]
        if own:
            words.append((index, SpokenWord(text_of_word, own[0].start, own[-1].end)))
    renumber = {old: new for new, (old, _) in enumerate(words)}
    phones = [SpokenPhone(p.phone, p.ipa, p.start, p.end,
                          None if p.word is None else renumber.get(p.word)) for p in phones]
    return tuple(w for _, w in words), tuple(phones)


def synthesize(text: str, voice: str = DEFAULT_VOICE, rate: int = DEFAULT_WPM,
               keep_unmapped: bool = False) -> Speech:
    """:meth:`Synthesizer.synthesize` in a fresh process, so that the same text always gives
    the same samples: espeak-ng's voice carries state from one utterance to the next inside
    a process (the phone times repeat, but the waveform and its last samples do not), and a
    new process starts from the same state every time (about 0.3 s)."""
    import json
    import subprocess
    import sys

    synthesizer()  # a missing espeak-ng is reported here, before a process is started
    request = json.dumps({"text": text, "voice": voice, "rate": int(rate),
                          "keep_unmapped": bool(keep_unmapped)})
    result = subprocess.run([sys.executable, "-m", __name__], input=request.encode("utf-8"),
                            capture_output=True, timeout=600)
    if result.returncode != 0:
        message = result.stderr.decode("utf-8", "replace").strip()
        raise SynthError(message if message.startswith("error:") else
                         f"error: the espeak-ng process failed: {message[-300:]}")
    return _speech_from_json(result.stdout)


def _speech_to_json(speech: Speech) -> bytes:
    """``speech`` as JSON (the samples' bytes in base64; floats exact), data only: what
    the child of :func:`synthesize` answers, so that nothing it sends is run."""
    import base64
    import json

    samples = np.ascontiguousarray(speech.samples)
    return json.dumps({
        "samples": base64.b64encode(samples.tobytes()).decode("ascii"),
        "dtype": samples.dtype.str, "sample_rate": int(speech.sample_rate),
        "words": [[w.text, w.start, w.end] for w in speech.words],
        "phones": [[None if p.phone is None else [p.phone.symbol, p.phone.stress],
                    p.ipa, p.start, p.end, p.word] for p in speech.phones],
        "voice": speech.voice, "rate": int(speech.rate), "text": speech.text}).encode("utf-8")


def _speech_from_json(payload: bytes) -> Speech:
    import base64
    import json

    data = json.loads(payload.decode("utf-8"))
    samples = np.frombuffer(base64.b64decode(data["samples"]), dtype=np.dtype(data["dtype"]))
    return Speech(samples.copy(), data["sample_rate"],
                  tuple(SpokenWord(*word) for word in data["words"]),
                  tuple(SpokenPhone(None if phone is None else Phone(*phone), ipa, start, end, word)
                        for phone, ipa, start, end, word in data["phones"]),
                  data["voice"], data["rate"], data["text"])


def _serve_one_request() -> int:
    """The child of :func:`synthesize`: a JSON request on stdin, the Speech as JSON on
    stdout (or the error on stderr, exit 1)."""
    import json
    import sys

    request = json.loads(sys.stdin.buffer.read().decode("utf-8"))
    try:
        speech = synthesizer().synthesize(request["text"], request["voice"], request["rate"],
                                          request.get("keep_unmapped", False))
    except SynthError as error:
        sys.stderr.write(str(error))
        return 1
    sys.stdout.buffer.write(_speech_to_json(speech))
    return 0


#: The share of a word's last phone given to the phones espeak-ng left out of its events
#: (a choice: the end of the sound, where a clipped /l/ or stop would be).
CLIPPED_SHARE = 0.4


def restore_clipped_endings(words, phones, pronounce) -> tuple[SpokenPhone, ...]:
    """``phones`` with the phones espeak-ng speaks but reports no event for put back: at the
    end of an utterance it folds a final /l/ (and at times a stop) into the vowel before it,
    "sell" reported as s ɛ. Where a word's reported phones are its pronunciation
    (``pronounce(word)``, espeak-ng's own rules) less one or two at the end, those take the
    last :data:`CLIPPED_SHARE` of its last phone. Words spoken as several (numbers) are
    left as they are."""
    counts: dict[str, int] = {}
    for word in words:
        counts[word.text] = counts.get(word.text, 0) + 1
    result = list(phones)
    for index, word in enumerate(words):
        if counts[word.text] != 1:
            continue
        own = [k for k, p in enumerate(result) if p.word == index and p.phone is not None]
        if not own:
            continue
        said = [result[k].phone.symbol for k in own]
        full = pronounce(word.text)
        if not full or not 0 < len(full) - len(said) <= 2:
            continue
        if [p.symbol for p in full[:len(said)]] != said:
            continue
        last = result[own[-1]]
        cut = last.start + (1 - CLIPPED_SHARE) * (last.end - last.start)
        missing = full[len(said):]
        step = (last.end - cut) / len(missing)
        added = [SpokenPhone(phone, "", cut + k * step, cut + (k + 1) * step, index)
                 for k, phone in enumerate(missing)]
        result[own[-1]:own[-1] + 1] = [SpokenPhone(last.phone, last.ipa, last.start, cut,
                                                   index), *added]
    return tuple(result)


_SYNTHESIZER: list = []


def synthesizer() -> Synthesizer:
    """The espeak-ng synthesiser; a :class:`SynthError` with the install hint when
    espeak-ng is not installed."""
    if not _SYNTHESIZER:
        engine = letter_to_sound()
        if engine is None or not hasattr(engine, "_lib"):
            raise SynthError("error: speech synthesis needs espeak-ng, which is not installed\n"
                             f"  hint: {INSTALL_HINT} (or the system's libespeak-ng1)")
        _SYNTHESIZER.append(Synthesizer(engine))
    return _SYNTHESIZER[0]


if __name__ == "__main__":
    # Served by the module under its own name, so that its Speech, SpokenWord and Phone
    # are the ones the parent's lipscript.speech.synth knows (not __main__'s).
    from lipscript.speech.synth import _serve_one_request as serve

    raise SystemExit(serve())
