"""What the parametric designs' parameter sets share: validation, overrides, a plain dict."""

from __future__ import annotations

import math
from dataclasses import asdict, fields, replace

from ..errors import InputError


class DesignParameters:
    """Mixin for frozen dataclasses of design parameters (all numbers, with defaults).

    Subclasses list ``UNITS`` and ``HELP`` per field (for ``--help``) and may name the method in
    ``METHOD`` (for messages).
    """

    METHOD = ""
    #: Per variant, the defaults that differ from the fields' (e.g. proportions a variant needs).
    VARIANT_DEFAULTS: dict = {}

    def _check_finite(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InputError(f"tripod parameter {f.name}: must be a finite number, got {value!r}")

    @classmethod
    def defaults(cls, variant: str | None = None):
        """The default parameters of ``variant`` (the fields' defaults, with ``VARIANT_DEFAULTS``)."""
        return cls(**cls.VARIANT_DEFAULTS.get(variant, {}))

    @classmethod
    def with_overrides(cls, overrides: dict, variant: str | None = None):
        """The defaults (of ``variant``) with ``overrides`` applied; unknown names are refused with
        the known ones."""
        names = {f.name for f in fields(cls)}
        for key in overrides:
            if key not in names:
                where = f" for method {cls.METHOD}" if cls.METHOD else ""
                raise InputError(f"tripod parameter {key!r}: unknown{where} (known: {', '.join(sorted(names))})")
        return replace(cls.defaults(variant), **overrides)

    def as_dict(self) -> dict:
        return asdict(self)
