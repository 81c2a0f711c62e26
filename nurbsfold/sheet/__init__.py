"""The sheet model: a folded sheet as panels of patches joined by creases and seams.

- :mod:`.panel`: :class:`~.panel.Panel`, a trimmed region of one patch placed in 3D and in the plane;
- :mod:`.crease`: :class:`~.crease.Crease`, where two panels meet, with its assignment and fold angle;
- :mod:`.model`: :class:`~.model.FoldedModel` (panels, creases, seams) and its :class:`~.model.Metrics`;
- :mod:`.pattern`: :class:`~.pattern.FlatPattern`, the flat drawing (outline, creases, rulings);
- :mod:`.io`: reading a sheet or its patches from a STEP file.
"""
