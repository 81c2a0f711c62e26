"""Counted nouns for messages and reports: ``count(1, "crease")`` is "1 crease", not "1 creases".

>>> count(1, "patch"), count(3, "patch"), count(0, "crease"), count(2, "vertex", "vertices")
('1 patch', '3 patches', '0 creases', '2 vertices')
"""

from __future__ import annotations


def plural(n: int, word: str, many: str | None = None) -> str:
    """``word`` for one, else ``many`` (default: ``word`` + "es" after s, x, ch, sh; + "s")."""
    if n == 1:
        return word
    if many is not None:
        return many
    return word + ("es" if word.endswith(("s", "x", "ch", "sh")) else "s")


def count(n: int, word: str, many: str | None = None) -> str:
    """``n`` and the noun in the right number."""
    return f"{n} {plural(n, word, many)}"
