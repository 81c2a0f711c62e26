"""STEP assemblies with names and colours, through OCCT's XCAF document (part of the OCCT layer).

A plain STEP translation names every part after the translator ("Open CASCADE STEP translator
7.9 1.N") and carries no colour.  Here the parts go into an XCAF document first: one assembly
named after the model, one component per part with its own name and surface colour, written by
``STEPCAFControl_Writer`` with names and colours on (AP214 ``PRODUCT`` names and
``STYLED_ITEM`` colours, which CAD programs and gmsh read).

OCCT writes the colour styles last, one presentation block per part, in the order of a map keyed
by shape addresses — which changes from one process to the next.  :func:`canonical_styles`
renumbers that tail of the file in a fixed order (the blocks sorted by the part they style), so
the same model gives the same file apart from its time stamp.
"""

from __future__ import annotations

import re

from OCP.Interface import Interface_Static
from OCP.Quantity import Quantity_Color, Quantity_TOC_sRGB
from OCP.STEPCAFControl import STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_AsIs
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_Name
from OCP.TDocStd import TDocStd_Document
from OCP.TopLoc import TopLoc_Location
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import XCAFDoc_ColorType, XCAFDoc_DocumentTool

from ..errors import ExportError
from .common import _check_report, _ts, is_valid
from .step_io import write_step_atomically


def _name(label, text: str) -> None:
    TDataStd_Name.Set_s(label, TCollection_ExtendedString(text))


def write_step_assembly(parts, assembly: str, path, *, check: bool = True) -> None:
    """Write ``parts`` — ``(shape, name, (r, g, b))`` with colour components in [0, 1] — as one
    STEP assembly called ``assembly`` (units mm), atomically.

    Raises
    ------
    ExportError
        If a part is invalid (BRepCheck, unless ``check=False``), or OCCT fails to translate or
        write.
    """
    doc = TDocStd_Document(TCollection_ExtendedString("MDTV-XCAF"))
    XCAFApp_Application.GetApplication_s().InitDocument(doc)
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    colours = XCAFDoc_DocumentTool.ColorTool_s(doc.Main())
    root = shapes.NewShape()
    _name(root, assembly)
    for shape, name, rgb in parts:
        shape = _ts(shape)
        if check and not is_valid(shape):
            raise ExportError(f"{path}: refusing to write the invalid part {name!r} ({_check_report(shape)})")
        label = shapes.AddShape(shape, False)
        _name(label, name)
        colour = Quantity_Color(float(rgb[0]), float(rgb[1]), float(rgb[2]), Quantity_TOC_sRGB)
        colours.SetColor(label, colour, XCAFDoc_ColorType.XCAFDoc_ColorSurf)
        colours.SetColor(label, colour, XCAFDoc_ColorType.XCAFDoc_ColorGen)
        component = shapes.AddComponent(root, label, TopLoc_Location())
        _name(component, name)
    shapes.UpdateAssemblies()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer = STEPCAFControl_Writer()
    writer.SetNameMode(True)
    writer.SetColorMode(True)
    if not writer.Transfer(doc, STEPControl_AsIs):
        raise ExportError(f"{path}: OCCT could not translate the assembly to STEP")
    write_step_atomically(writer, path, canonical_styles)


_ENTITY = re.compile(r"^#(\d+) = ", re.M)
_REF = re.compile(r"#(\d+)")
_ROOT = "MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION"


def canonical_styles(text: str) -> str:
    """``text`` (a STEP file) with its trailing colour-style entities renumbered in a fixed order:
    the presentation blocks sorted by the entities they refer to outside the tail, each block's
    entities numbered depth first.  The text is returned unchanged when the tail is not of that
    form (an entity before it refers into it, or it holds no presentation block)."""
    start = text.find(f"= {_ROOT}(")
    end = text.find("ENDSEC;", start)
    if start < 0 or end < 0:
        return text
    start = text.rfind("\n", 0, start) + 1
    head, tail, rest = text[:start], text[start:end], text[end:]
    marks = list(_ENTITY.finditer(tail))
    bodies = {int(m.group(1)): tail[m.end(): (marks[k + 1].start() if k + 1 < len(marks) else len(tail))]
              for k, m in enumerate(marks)}
    ids = sorted(bodies)
    if not ids or ids != list(range(ids[0], ids[0] + len(ids))):
        return text
    if any(int(r) in bodies for r in _REF.findall(head)):
        return text
    refs = {i: [int(r) for r in _REF.findall(body)] for i, body in bodies.items()}
    roots = [i for i in ids if bodies[i].startswith(_ROOT)]
    roots.sort(key=lambda i: [r for r in refs[i] if r not in bodies])
    order, seen = [], set()

    def visit(i):
        stack = [i]
        while stack:
            j = stack.pop()
            if j in seen:
                continue
            seen.add(j)
            order.append(j)
            stack += [r for r in reversed(refs[j]) if r in bodies and r not in seen]

    for root in roots:
        visit(root)
    for i in ids:                      # anything no block reaches, in its own order
        visit(i)
    new = {old: ids[0] + k for k, old in enumerate(order)}
    renumber = lambda m: f"#{new.get(int(m.group(1)), int(m.group(1)))}"      # noqa: E731
    out = "".join(f"#{new[i]} = " + _REF.sub(renumber, bodies[i]) for i in order)
    return head + out + rest
