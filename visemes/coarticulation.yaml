# The speech model's parameters (`@interp speech`; docs/motion.md).
#
# Dominance blending after Cohen & Massaro (1993): every phone (a timeline keyframe and its
# interval [start, end)) exerts a dominance over time, and each frame's weights are the
# dominance-weighted mean of the phones' poses. lipscript's dominance of a phone is
#   inside its interval:   magnitude * (1 + (p / hold)^2),  p = (t - start)(end - t) / (end - start)
#   before it (t < start): magnitude * (1 - (d / anticipation)^2)^2 for d = start - t < anticipation
#   after it  (t >= end):  magnitude * (1 - (d / carryover)^2)^2   for d = t - end < carryover
# and 0 farther away. The inside term grows toward the middle of a phone, so long phones
# reach and hold their targets; the outside terms are smooth bumps of finite reach (in
# seconds), so neighbours shape each other and a pause far from speech is exactly the rest
# pose. Every term has zero slope at the interval's edges: the weights are C1.
#
# Magnitudes follow the "lip-heavy / lip-light" split of Cohen & Massaro and JALI (Edwards
# et al. 2016): phones whose lip shape is their identity (bilabials, labiodentals, rounded
# vowels and w) dominate; consonants made with the tongue leave the lips free to take their
# neighbours' shape (low magnitude). Reaches: anticipatory rounding starts 100-250 ms before
# a rounded vowel in English (Bell-Berti & Harris 1979, 1982) and carry-over rounding is
# shorter; the other reaches are chosen so that transitions between phones of ordinary
# length (70-150 ms) take 60-120 ms, the span of bell-shaped lip movements at 10-25 cm/s
# (PHONETICS.md). All numbers here are choices within those ranges, not measurements.

# Every class not listed below takes these.
defaults: {magnitude: 0.6, anticipation: 0.12, carryover: 0.10}

# The growth of dominance inside a phone, s: the smaller, the sooner a phone holds.
hold: 0.03

classes:
  sil: {magnitude: 1.0, anticipation: 0.10, carryover: 0.12}
  PP: {magnitude: 1.0, anticipation: 0.10, carryover: 0.08}
  PP.end: {magnitude: 0.6, anticipation: 0.06, carryover: 0.08}
  FF: {magnitude: 1.0, anticipation: 0.10, carryover: 0.12}
  TH: {magnitude: 0.5}
  DD: {magnitude: 0.3}
  kk: {magnitude: 0.25}
  CH: {magnitude: 0.6, anticipation: 0.14}
  SS: {magnitude: 0.35}
  nn: {magnitude: 0.3}
  ll: {magnitude: 0.35}
  RR: {magnitude: 0.5, anticipation: 0.16}
  ww: {magnitude: 1.0, anticipation: 0.24, carryover: 0.12}
  aa: {magnitude: 1.0}
  E: {magnitude: 0.9}
  ih: {magnitude: 0.9}
  oh: {magnitude: 1.0, anticipation: 0.24, carryover: 0.12}
  ou: {magnitude: 1.0, anticipation: 0.26, carryover: 0.12}

# The jaw channel (docs/motion.md "Jaw and lips"; JALI, Edwards et al. 2016): the jaw's
# angle is blended apart from the lips' weights, from each phone's jaw target (its pose's
# own angle; vowels scaled by `prosody` below), with these dominances (the same formulas,
# magnitudes relative to each other; `angle`, degrees, a class's jaw target instead of its
# pose's own). Sibilants and alveolars need the teeth nearly together (PHONETICS.md:
# alveolars 2-5 mm of incisor opening, /s/ the teeth nearly together), so their jaw dominates its
# neighbours' far more than their lips do; a bilabial or labiodental lets the jaw rise
# toward its own (the closure itself is the lips' constraint); velars and /h/ leave the
# jaw to the vowels round them (their tongue body follows the jaw, Keating et al. 1994).
jaw:
  defaults: {magnitude: 1.0, anticipation: 0.12, carryover: 0.10}
  classes:
    sil: {magnitude: 1.0, anticipation: 0.10, carryover: 0.12}
    SS: {magnitude: 6.0, anticipation: 0.07, carryover: 0.06}
    CH: {magnitude: 6.0, anticipation: 0.07, carryover: 0.06, angle: 1.0}
    DD: {magnitude: 6.0, anticipation: 0.08, carryover: 0.07, angle: 1.5}
    nn: {magnitude: 6.0, anticipation: 0.08, carryover: 0.07, angle: 1.5}
    TH: {magnitude: 1.0}
    ll: {magnitude: 1.0}
    PP: {magnitude: 1.5, anticipation: 0.10, carryover: 0.08}
    PP.end: {magnitude: 1.0}
    FF: {magnitude: 1.0}
    kk: {magnitude: 0.5}
    RR: {magnitude: 1.0}

# Prosody (lipscript/motion/prosody.py). A vowel's jaw target is its pose's angle times
# its stress's `jaw` factor and the duration factor; its weight vector is `lips` of its
# pose and the rest of the rest pose. Unstressed vowels are shorter and less open than
# stressed ones (Lindblom 1963; de Jong 1995: stress is a larger jaw and lip gesture).
#   stress:   per stress digit (ARPAbet 1, 2, 0) the jaw factor, the lip amplitude and
#             how much faster the vowel's jaw dominance grows inside it (the factor
#             on (p / hold)^2; its reach outside stays its class's).
#   reduced:  unstressed vowels of these phonemes are a neutral mid shape (schwa): the jaw
#             at most `jaw` degrees, the lips at `lips` of their class.
#   duration: factor (duration / table duration)^exponent, within [low, high]: phrase-final
#             lengthening and slow speech open more, fast speech less (undershoot).
#   rounding: the lip dominance of these classes in a stressed syllable is `magnitude`
#             times their own, so a short stressed /w/ /u/ /o/ reaches its rounding.
prosody:
  stress:
    primary: {jaw: 1.2, lips: 1.0, dominance: 2.0}
    secondary: {jaw: 1.0, lips: 1.0, dominance: 2.0}
    unstressed: {jaw: 0.6, lips: 0.7, dominance: 4.0}
  reduced: {phonemes: [AH, AX, ER, IH], jaw: 1.0, lips: 0.35}
  duration: {exponent: 0.25, low: 0.85, high: 1.1}
  rounding: {classes: [ww, ou, oh], magnitude: 8.0}

# Hard articulatory constraints, applied to every blended frame (docs/motion.md).
# closure: the bilabial closure. Over the closure interval the inner lip edges meet (each
#   upper/lower pair at its rest gap, at the midpoint of where the blend puts them), by the
#   finite-element response of the face to closing each pair (extra pose columns); the
#   correction ramps in smoothly over `ramp_in` s before the interval and out over
#   `ramp_out` s after it. The rest of the face (the jaw, the rounding) keeps the blend's
#   anticipation.
# contact: the labiodental contact. Over the interval the pose is the class's own (the lower
#   lip under the upper incisors), ramped in and out the same way.
# crossing: no upper/lower inner-lip pair ever comes closer than `min_gap` cm (the upper
#   lip never passes below the lower one).
constraints:
  closure: {classes: [PP, PP.start], ramp_in: 0.08, ramp_out: 0.05}
  contact: {classes: [FF], ramp_in: 0.15, ramp_out: 0.11}
  crossing: {min_gap: 0.0}
