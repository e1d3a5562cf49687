"""What ``lipc solve`` and ``lipc visemes`` print: a solved viseme's report, the table."""

from __future__ import annotations

from ..errors import VisemeError
from .library import Library


def solve_report(name: str, face=None, library: Library | None = None, method=None) -> dict:
    """The report of one pose: ``name`` a viseme class or phoneme symbol, optionally with a
    state (``p.start``). Lengths in cm: ``residual`` (max |achieved − target| over the
    prescribed DOFs), ``opening``, ``width``, ``protrusion`` (lipscript.measure),
    ``largest`` (the largest node translation); ``energy`` the strain energy ½DᵀKD; the
    three lip measures of the rest face under ``rest``; ``jaw`` the jaw's angle (degrees,
    the rotation of the chin's skin fitted to the pose), ``aperture`` the mouth opening
    seen from the front (``width``, ``height``, cm), ``penetration`` the worst depth of each
    contact pair (cm) and ``tongue_tip_visible`` whether the tongue's tip shows in the front
    view (:mod:`lipscript.face.contact`). ``method`` solves the pose alone with that method
    instead of the file's (uncached)."""
    import numpy as np

    from ..face.contact import Contacts
    from ..measure import aperture, lip_shape
    from .library import load_library
    from .solve import solve_library, solve_pose

    if face is None:
        from ..face import default_face

        face = default_face()
    library = library if library is not None else load_library()
    try:
        viseme, state = library.resolve(name)
    except VisemeError as error:  # the name is the command line's: no file to point at
        raise VisemeError(f"lipc solve: error: {error}") from None
    if method is None or method == viseme.method:
        solved = solve_library(face, library)
        row = solved.index(viseme.name, state)
        field = solved.displacements[row]
        energy, residual = float(solved.energies[row]), float(solved.residuals[row])
        count, cached = int(solved.target_counts[row]), solved.from_cache
    else:
        field, energy, residual, count = solve_pose(face, viseme, state, method)
        cached = False
    positions = face.rest_positions() + field[:, :3]
    shape = lip_shape(face, positions)
    rest = lip_shape(face, face.rest_positions())
    contacts = Contacts(face)
    skin_count = face.skin.node_count
    jaw = face.jaw.angle_of(field[:skin_count, :3]) if face.jaw is not None else 0.0
    return {
        "name": name,
        "viseme": viseme.name,
        "state": state,
        "method": method or viseme.method,
        "constraints": count,
        "residual": residual,
        "energy": energy,
        **shape.as_dict(),
        "jaw": round(float(jaw), 12),
        "aperture": aperture(face, positions).as_dict(),
        "penetration": contacts.penetration(positions),
        "tongue_tip_visible": contacts.tongue_tip_visible(positions),
        "largest": float(np.linalg.norm(field[:, :3], axis=1).max()),
        "rest": rest.as_dict(),
        "source": viseme.source,
        "cached": cached,
    }


def format_solve_report(report: dict) -> str:
    label = report["viseme"] + (f".{report['state']}" if report["state"] else "")
    heading = f"viseme {label}"
    if report["name"] not in (report["viseme"], label):
        heading += f" (for '{report['name']}')"
    rest = report["rest"]
    lines = [
        f"{heading}: {report['constraints']} prescribed DOFs, {report['method']} solve",
        f"  residual    {report['residual']:.2e} cm",
        f"  energy      {report['energy']:.6g}",
        f"  opening     {report['opening']:.3f} cm   (rest {rest['opening']:.3f})",
        f"  width       {report['width']:.3f} cm   (rest {rest['width']:.3f})",
        f"  protrusion  {report['protrusion']:.3f} cm",
        f"  jaw         {report['jaw']:.2f} degrees",
        f"  aperture    {report['aperture']['width']:.3f} x {report['aperture']['height']:.3f} cm   (width x height)",
        "  penetration " + ", ".join(f"{pair} {depth:.4f}" for pair, depth in report["penetration"].items()) + " cm",
        f"  tongue tip  {'visible' if report['tongue_tip_visible'] else 'hidden'} (front view)",
        f"  largest     {report['largest']:.3f} cm   (node translation)",
        f"  source      {report['source']}",
    ]
    return "\n".join(lines)


def visemes_table(library: Library | None = None) -> dict:
    """``{"visemes": [...], "phonemes": {symbol: class}}`` for the library and its table."""
    from .library import load_library

    library = library if library is not None else load_library()
    by_class = {name: [] for name in library.visemes}
    for phoneme in library.table.phonemes():
        by_class[phoneme.viseme].append(phoneme.symbol)
    return {
        "visemes": [
            {"name": name, "phonemes": by_class[name], "states": list(viseme.states),
             "description": viseme.description, "source": viseme.source,
             "method": viseme.method}
            for name, viseme in library.visemes.items()
        ],
        "phonemes": {p.symbol: p.viseme for p in library.table.phonemes()},
    }


def format_visemes_table(table: dict) -> str:
    rows = [("class", "states", "phonemes", "description")]
    for entry in table["visemes"]:
        rows.append((entry["name"], " ".join(entry["states"]) or "-",
                     " ".join(entry["phonemes"]), entry["description"].split("\n")[0]))
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    return "\n".join(
        f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]:<{widths[2]}}  {r[3]}".rstrip()
        for r in rows
    )
