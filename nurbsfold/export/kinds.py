"""The kinds of output files :func:`nurbsfold.export.bundle.write_outputs` writes, by name
(``--outputs step,dxf``), apart from the writers: the command line lists and checks them without
loading OpenCascade or ezdxf."""

from __future__ import annotations

from ..errors import InputError

#: The suffixes written for a model called ``name``: ``name.step``, ``name-surface.step``, ...
OUTPUTS = (".step", "-surface.step", ".dxf", ".svg", ".fold", ".png", ".json")
#: The output kinds by name (``--outputs step,dxf``) and their suffixes, in writing order.
OUTPUT_KINDS = dict(zip(("step", "surface", "dxf", "svg", "fold", "png", "json"), OUTPUTS))


def output_kinds(outputs=None) -> tuple[str, ...]:
    """The output kinds ``outputs`` names, in writing order: ``None`` for all of them, or names
    of :data:`OUTPUT_KINDS` as an iterable or one comma-separated string.

    Examples
    --------
    >>> output_kinds("json, dxf")
    ('dxf', 'json')
    >>> output_kinds(None) == tuple(OUTPUT_KINDS)
    True
    >>> output_kinds("dxf,stl")
    Traceback (most recent call last):
    ...
    nurbsfold.errors.InputError: outputs: unknown kind 'stl' (known: step, surface, dxf, svg, fold, png, json)
    """
    if outputs is None:
        return tuple(OUTPUT_KINDS)
    names = outputs.split(",") if isinstance(outputs, str) else list(outputs)
    names = [str(n).strip() for n in names if str(n).strip()]
    for n in names:
        if n not in OUTPUT_KINDS:
            raise InputError(f"outputs: unknown kind {n!r} (known: {', '.join(OUTPUT_KINDS)})")
    if not names:
        raise InputError(f"outputs: name at least one of {', '.join(OUTPUT_KINDS)}")
    return tuple(k for k in OUTPUT_KINDS if k in names)


def output_steps(outputs=None) -> int:
    """How many steps :func:`write_outputs` reports to ``progress`` for the kinds ``outputs``:
    the flat pattern and the metrics, one per file but the JSON, and the shell before the
    surface STEP."""
    kinds = output_kinds(outputs)
    return 2 + sum(k != "json" for k in kinds) + ("surface" in kinds)
