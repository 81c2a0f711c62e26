"""Exporters of nurbsfold: flat pattern drawings (DXF, SVG), previews (PNG) and solids.

Every writer is atomic: the target file appears complete or not at all (see
:mod:`nurbsfold.atomic`), and write failures raise :class:`~nurbsfold.errors.ExportError`.
"""
