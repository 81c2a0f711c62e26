"""Collisions between faces: the pairs of faces of a sheet that pass through each other."""

from __future__ import annotations

from OCP.BOPAlgo import BOPAlgo_ArgumentAnalyzer
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_VERTEX
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape

from .common import _sewing, _ts

def self_intersections(faces, tolerance: float = 1e-7) -> list[tuple[int, int]]:
    """Pairs (i, j), i < j, of ``faces`` that pass through each other: OCCT's Boolean
    self-interference check (BOPAlgo_ArgumentAnalyzer) on the faces sewn into a sheet, keeping
    the interferences between two faces that share no vertex — faces meeting along a crease, a
    seam or at a corner touch there by design.  An edge or vertex in an interference stands for
    the faces it bounds."""
    originals = [_ts(f) for f in faces]
    sewing = _sewing(originals, tolerance)
    sewn = sewing.SewedShape()
    index = [sewing.Modified(f) if sewing.IsModified(f) else f for f in originals]
    ancestors = TopTools_IndexedDataMapOfShapeListOfShape()
    for kind in (TopAbs_EDGE, TopAbs_VERTEX):
        TopExp.MapShapesAndAncestors_s(sewn, kind, TopAbs_FACE, ancestors)

    def owners(shape) -> set[int]:
        if shape.ShapeType() == TopAbs_FACE:
            shapes = [shape]
        elif ancestors.Contains(shape):
            shapes = list(ancestors.FindFromKey(shape))
        else:
            return set()
        return {i for i, f in enumerate(index) for s in shapes if f.IsSame(s)}

    vertices = [_vertices(f) for f in index]
    analyzer = BOPAlgo_ArgumentAnalyzer()
    analyzer.SetShape1(sewn)
    analyzer.ArgumentTypeMode = False
    analyzer.SelfInterMode = True
    analyzer.Perform()
    pairs = set()
    for result in analyzer.GetCheckResult():
        shapes = list(result.GetFaultyShapes1()) + list(result.GetFaultyShapes2())
        if len(shapes) < 2:
            continue            # a face against itself: its own edges' tolerances, not a collision
        for i in owners(shapes[0]):
            for j in owners(shapes[1]):
                if i != j and not any(v.IsSame(w) for v in vertices[i] for w in vertices[j]):
                    pairs.add((min(i, j), max(i, j)))
    return sorted(pairs)


def _vertices(face) -> list:
    out, exp = [], TopExp_Explorer(face, TopAbs_VERTEX)
    while exp.More():
        out.append(exp.Current())
        exp.Next()
    return out
