"""Conformation parameters of the parametric face (Parke 1982's conformation parameters).

Each parameter has a default (an average adult, centimetres unless said otherwise) and a
range inside which the face stays a valid mesh; :func:`resolve_conformation` validates user
values against them. The defaults follow PHONETICS.md where it gives a figure (mouth width
4.9 cm, lip height 2.0 cm, eye line to chin about 9.4 cm); the rest are choices made to
look like an average adult face.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import FaceError


@dataclass(frozen=True)
class Parameter:
    """One conformation parameter: its default, its valid range and what it means."""

    default: float
    low: float
    high: float
    unit: str
    meaning: str


#: The conformation parameters, in the order ``docs/face.md`` lists them.
PARAMETERS: dict[str, Parameter] = {
    "face_width": Parameter(13.2, 12.0, 14.5, "cm", "width of the face mask (its widest point, at the temples)"),
    "face_height": Parameter(14.3, 12.5, 16.0, "cm", "top of the mask (forehead) to the chin bottom"),
    "jaw_width": Parameter(10.6, 8.8, 12.4, "cm", "width of the lower face at the jaw angles"),
    "chin_length": Parameter(3.3, 2.6, 4.2, "cm", "bottom of the lower lip to the chin bottom"),
    "chin_protrusion": Parameter(0.6, 0.0, 1.2, "cm", "how far the chin stands forward of the sulcus"),
    "mouth_width": Parameter(4.9, 4.2, 5.8, "cm", "corner to corner of the vermilion border"),
    "upper_lip_thickness": Parameter(1.0, 0.7, 1.3, "cm", "height of the upper vermilion at the midline"),
    "lower_lip_thickness": Parameter(0.98, 0.7, 1.3, "cm", "height of the lower vermilion at the midline"),
    "lip_protrusion": Parameter(0.45, 0.2, 0.8, "cm", "how far the vermilion bulges out of the skin"),
    "nose_length": Parameter(2.9, 2.5, 3.05, "cm", "eye line to the nose tip, vertically"),
    "nose_width": Parameter(3.4, 2.8, 4.2, "cm", "width across the nostril wings (alae)"),
    "nose_projection": Parameter(2.3, 1.6, 3.0, "cm", "how far the nose tip stands out of the face"),
    "cheek_fullness": Parameter(1.0, 0.0, 2.0, "ratio", "fullness of the cheeks (0 hollow, 2 round)"),
    # The rest of the head (lipscript/face/head.py; Farkas 1994 for the head and ear).
    "head_length": Parameter(18.8, 17.5, 20.5, "cm", "glabella to opisthocranion (the skull, under the hair)"),
    "head_breadth": Parameter(14.8, 13.5, 16.0, "cm", "euryon to euryon (the skull, under the hair)"),
    "head_height": Parameter(22.5, 20.5, 24.5, "cm", "menton (chin bottom) to the vertex (the skull's top)"),
    "neck_circumference": Parameter(36.5, 32.0, 41.0, "cm", "round the neck below the jaw"),
    "ear_length": Parameter(6.3, 5.5, 7.4, "cm", "the ear's top to its lobe"),
    "ear_protrusion": Parameter(1.8, 1.2, 2.4, "cm", "how far the helix stands out of the head"),
}

#: The parameters of the rest of the head: they move no skin node, only the head's parts.
HEAD_PARAMETERS = ("head_length", "head_breadth", "head_height", "neck_circumference", "ear_length",
                   "ear_protrusion")


@dataclass(frozen=True)
class Conformation:
    """Validated conformation values, all parameters present (see :data:`PARAMETERS`)."""

    face_width: float
    face_height: float
    jaw_width: float
    chin_length: float
    chin_protrusion: float
    mouth_width: float
    upper_lip_thickness: float
    lower_lip_thickness: float
    lip_protrusion: float
    nose_length: float
    nose_width: float
    nose_projection: float
    cheek_fullness: float
    head_length: float
    head_breadth: float
    head_height: float
    neck_circumference: float
    ear_length: float
    ear_protrusion: float

    def ratio(self, name: str) -> float:
        """The value of ``name`` divided by its default (1.0 at the default face)."""
        return getattr(self, name) / PARAMETERS[name].default

    def head(self) -> dict:
        """The head's parameters (:data:`HEAD_PARAMETERS`), name -> value."""
        return {name: getattr(self, name) for name in HEAD_PARAMETERS}

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name in PARAMETERS}


def resolve_conformation(values: dict) -> Conformation:
    """Fill in defaults and check ``values`` (name -> number) against the valid ranges.

    Raises
    ------
    FaceError
        For an unknown parameter name, a non-number or a value out of range.
    """
    unknown = sorted(set(values) - set(PARAMETERS))
    if unknown:
        known = ", ".join(PARAMETERS)
        raise FaceError(f"default face: unknown conformation parameter '{unknown[0]}' (known: {known})")
    resolved = {}
    for name, parameter in PARAMETERS.items():
        value = values.get(name, parameter.default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise FaceError(f"default face: conformation parameter '{name}' must be a number, got {value!r}")
        value = float(value)
        if not parameter.low <= value <= parameter.high:
            raise FaceError(
                f"default face: conformation parameter '{name}' = {value:g} {parameter.unit} is out of"
                f" range [{parameter.low:g}, {parameter.high:g}]"
            )
        resolved[name] = value
    return Conformation(**resolved)
