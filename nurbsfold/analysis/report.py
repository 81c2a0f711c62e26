"""The result of an analysis: :class:`Analysis`, as readable text, as JSON and as a picture.

``Analysis.to_dict()`` is the JSON (every dataclass as a dict, numpy values as plain numbers,
lengths in mm, angles in degrees where the key says ``_deg``); ``Analysis.text()`` says the same
for a terminal; ``Analysis.png()`` renders the picture (:mod:`nurbsfold.analysis.plot`).
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import asdict, dataclass, field, is_dataclass
from pathlib import Path

import numpy as np

from .._words import count
from ..atomic import atomic_write
from .creases import CreaseReport
from .surfaces import KINDS, PatchReport


@dataclass
class Analysis:
    """Patches and creases of a folded sheet, and the verdict on a developable twin.

    Attributes
    ----------
    name, source, path:
        What was analysed: ``source`` is ``"step"``, ``"obj"``, ``"fold"``, ``"model"`` (a
        FoldedModel), ``"mesh model"`` or ``"mesh"``.
    size:
        Diagonal of the bounding box (mm).
    patches, creases:
        :class:`~nurbsfold.analysis.surfaces.PatchReport` and
        :class:`~nurbsfold.analysis.creases.CreaseReport` lists.
    seams:
        B-rep edges shared by two faces without a fold: ``count`` and the largest normal jump
        ``g1_rad``.
    verdict:
        ``developable`` (every patch), ``twin_plausible``, ``max_kl2``, ``worst`` (patch name and
        point), ``warped`` (the warped regions) and a ``summary`` sentence.
    """

    name: str
    source: str
    path: str | None
    size: float
    patches: list
    creases: list
    seams: dict
    verdict: dict
    options: dict
    timings: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    drawing: object = field(default=None, repr=False)

    # ------------------------------------------------------------------------- summaries
    def kinds(self) -> dict:
        """Number of patches of each kind, in :data:`~nurbsfold.analysis.surfaces.KINDS` order."""
        c = Counter(p.kind for p in self.patches)
        return {k: c[k] for k in KINDS if c[k]}

    def patch(self, name: str) -> PatchReport:
        """The patch called ``name``."""
        for p in self.patches:
            if p.name == name:
                return p
        raise KeyError(name)

    def to_dict(self) -> dict:
        """The whole analysis as JSON-ready data (no numpy types, no NaN)."""
        out = {"name": self.name, "source": self.source, "path": self.path, "size_mm": self.size,
               "kinds": self.kinds(), "verdict": self.verdict,
               "patches": [_plain(p) for p in self.patches],
               "creases": [_crease_dict(c) for c in self.creases],
               "seams": self.seams, "options": self.options, "timings_s": self.timings,
               "warnings": list(self.warnings)}
        return _plain(out)

    def json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n"

    def write_json(self, path) -> Path:
        """Write :meth:`to_dict` as JSON to ``path``, atomically."""
        text = self.json()
        with atomic_write(path, "w") as fh:
            fh.write(text)
        return Path(path)

    def png(self) -> bytes:
        """The picture: the folded form with patch kinds coloured and rulings drawn, beside the
        flat pattern when there is one."""
        from .plot import render

        return render(self)

    def write_png(self, path) -> Path:
        """Write :meth:`png` to ``path``, atomically."""
        data = self.png()
        with atomic_write(path, "wb") as fh:
            fh.write(data)
        return Path(path)

    # ------------------------------------------------------------------------------ text
    def text(self) -> str:
        """A readable report for the terminal."""
        lines = [f"nurbsfold analysis of {self.name} ({_SOURCES.get(self.source, self.source)}, "
                 f"{count(len(self.patches), 'patch')}), size {self.size:.6g} mm", ""]
        v = self.verdict
        lines.append(f"Verdict: {v['summary']}")
        for w in v.get("warped", []):
            lines.append(f"  warped: {w['patch']}: max |K|L² {w['max_kl2']:.3g} at {_pt(w['worst_point'])}, "
                         f"region {_pt(w['box'][0])} .. {_pt(w['box'][1])}, {100 * w['fraction']:.0f}% of the patch")
        kinds = ", ".join(f"{n} {k}" for k, n in self.kinds().items())
        lines += ["", f"Patches: {kinds}",
                  f"  {'#':>3}  {'name':<22} {'kind':<16} {'fit':>8} {'max|K|L²':>9}  details"]
        for p in self.patches:
            lines.append(f"  {p.index + 1:>3}  {p.name[:22]:<22} {p.kind:<16} {p.fit_error:8.1e} {p.max_kl2:9.1e}  "
                         f"{_details(p)}")
        lines += ["", f"Creases: {len(self.creases)}" + (
            f" (smooth seams: {self.seams['count']}, largest G1 jump {self.seams['g1_rad']:.1e} rad)"
            if self.seams.get("count") else "")]
        names = {p.index: p.name for p in self.patches}
        for c in self.creases:
            lines += _crease_text(c, names)
        if self.warnings:
            lines += ["", "Warnings:"] + [f"  {w}" for w in self.warnings]
        if self.timings:
            lines += ["", "Time: " + ", ".join(f"{k} {v:.2f} s" for k, v in self.timings.items())]
        return "\n".join(lines) + "\n"


_SOURCES = {"step": "STEP", "obj": "OBJ mesh", "fold": "FOLD", "model": "FoldedModel", "mesh model": "MeshModel",
            "mesh": "mesh"}


def _pt(p) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in p) + ")"


def _vec(p) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in p) + ")"


def _details(p: PatchReport) -> str:
    bits = []
    if p.kind == "plane" and p.normal is not None:
        bits.append(f"normal {_vec(p.normal)}")
    if p.direction is not None:
        bits.append(f"direction {_vec(p.direction)}")
    if p.apex is not None:
        bits.append(f"apex {_pt(p.apex)}")
    if p.rulings and p.kind not in ("plane", "non-developable"):
        bits.append(f"{len(p.rulings)} rulings ({p.ruling_source})")
    if p.declared_kind is not None and p.declared_kind != p.kind:
        bits.append(f"built as {p.declared_kind}")
    if p.angle_defect is not None and p.kind == "non-developable":
        bits.append(f"angle defect {p.angle_defect:.2g} rad")
    if p.parameters:
        (u0, u1), (v0, v1) = p.parameters["u"], p.parameters["v"]
        bits.append(f"U {u0:.6g} .. {u1:.6g}, V {v0:.6g} .. {v1:.6g}")
    bits.append(p.surface)
    return "; ".join(bits)


def _crease_text(c: CreaseReport, names: dict) -> list[str]:
    pairs = ", ".join(" | ".join(names.get(i, str(i)) for i in pair) for pair in c.patches[:4])
    if len(c.patches) > 4:
        pairs += f", ... ({len(c.patches)} pairs)"
    fold = c.fold_angle_deg
    out = [f"  {c.name}: length {c.length:.5g} mm between {pairs}",
           f"     {c.assignment}, fold angle {fold['min']:.4g} .. {fold['max']:.4g} deg; "
           f"{'planar' if c.planar else 'NOT planar'} (max distance to the best plane {c.planarity:.2g} of its length)"]
    k, t = c.curvature, c.torsion
    infl = ", ".join(f"{100 * x['fraction']:.0f}% ({x['kind']})" for x in c.inflections) or "none"
    out.append(f"     curvature {k['min']:.3g} .. {k['max']:.3g} /mm, torsion up to "
               f"{(t['max_abs'] or 0.0):.3g} /mm; inflections: {infl}")
    pieces = ", ".join(_piece(p) for p in c.pieces)
    out.append(f"     pieces: {pieces}")
    ft = c.fuchs_tabachnikov
    if ft["aligned"] is None:
        out.append(f"     Fuchs–Tabachnikov: {ft['note']}")
    else:
        state = "aligned" if ft["aligned"] else "NOT aligned"
        agree = "agrees with" if ft["agrees_with_planarity"] else "CONTRADICTS"
        out.append(f"     Fuchs–Tabachnikov: rulings {state} across the crease in the development (max mismatch "
                   f"{ft['max_mismatch_deg']:.3g} deg over {ft['samples']} samples): {agree} the planarity")
    return out


def _piece(p: dict) -> str:
    extra = f" r={p['radius']:.4g}" if p["kind"] == "arc" else (f" {p['conic']}" if p["kind"] == "conic" else "")
    return f"{p['kind']}{extra} {100 * p['from']:.0f}-{100 * p['to']:.0f}%"


def _crease_dict(c: CreaseReport) -> dict:
    return {k: _plain(getattr(c, k)) for k in c.__dataclass_fields__ if k not in ("polyline", "samples")}


def _plain(value):
    """Dataclasses, numpy arrays and numbers as JSON-ready Python values (NaN/inf -> None)."""
    if is_dataclass(value) and not isinstance(value, type):
        value = asdict(value)
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value


def verdict(patches: list, options) -> dict:
    """The developable-twin verdict of analysed patches."""
    worst = max(patches, key=lambda p: p.max_kl2)
    warped = [p for p in patches if not p.developable]
    total = sum(p.area for p in patches) or 1.0
    frac = sum(p.area * (p.warped[0].fraction if p.warped else 1.0) for p in warped) / total
    plausible = worst.max_kl2 <= options.plausible
    regions = [{"patch": p.name, **_plain(w)} for p in warped for w in p.warped]
    if not warped:
        every = "the patch is" if len(patches) == 1 else f"all {len(patches)} patches are"
        summary = (f"developable: {every} (max |K|·L² {worst.max_kl2:.2g} <= "
                   f"{options.developable:g}); a developable digital twin is plausible")
    else:
        summary = (f"{len(warped)} of {count(len(patches), 'patch')} {'is' if len(warped) == 1 else 'are'} NOT developable (worst {worst.name}: max |K|·L² "
                   f"{worst.max_kl2:.3g} at {_pt(worst.worst_point)}; warped area about {100 * frac:.0f}%); "
                   + ("a developable twin is still plausible (|K|·L² <= "
                      f"{options.plausible:g}: slightly warped)" if plausible else
                      f"a developable twin is not plausible (|K|·L² > {options.plausible:g}): "
                      "the surface is doubly curved there"))
    return {"developable": not warped, "twin_plausible": bool(plausible), "max_kl2": float(worst.max_kl2),
            "worst": {"patch": worst.name, "point": worst.worst_point}, "warped_area_fraction": float(frac),
            "warped": regions, "summary": summary}
