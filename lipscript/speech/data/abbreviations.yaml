# Abbreviations and symbols that lipscript spells out in quoted text (lipscript/speech/numbers.py).
# Keys are matched without regard to case; the value is the words spoken. An abbreviation's
# period is part of it and does not end a sentence, so an abbreviation that is also a word
# (no., in., sat., mar.) is left out: "sat." ends a sentence. One without a period (km) is
# used only for a word the dictionary lacks. Add an entry to spell out another one.
abbreviations:
  dr.: doctor
  mr.: mister
  mrs.: missus
  ms.: miz
  prof.: professor
  st.: saint
  jr.: junior
  sr.: senior
  mt.: mount
  ave.: avenue
  rd.: road
  vs.: versus
  etc.: et cetera
  e.g.: for example
  i.e.: that is
  approx.: approximately
  dept.: department
  inc.: incorporated
  ltd.: limited
  corp.: corporation
  gov.: governor
  capt.: captain
  lt.: lieutenant
  sgt.: sergeant
  jan.: january
  feb.: february
  apr.: april
  aug.: august
  sept.: september
  sep.: september
  oct.: october
  nov.: november
  dec.: december
  mon.: monday
  tue.: tuesday
  thu.: thursday
  fri.: friday
  km: kilometers
  kg: kilograms
  cm: centimeters
  mm: millimeters
  ft.: feet
  lb.: pounds
  lbs.: pounds
  oz.: ounces
# Symbols standing alone (or, for % and the currencies, written onto a number: 50%, $5).
symbols:
  "&": and
  "%": percent
  "+": plus
  "=": equals
  "@": at
  "$": dollars
  "£": pounds
  "€": euros
