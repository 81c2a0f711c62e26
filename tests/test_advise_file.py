"""``nurbsfold advise FILE``: the advisor reads a model through the analysis of its STEP file."""

from __future__ import annotations

import pytest

from nurbsfold.advice.advisor import advise
from nurbsfold.advice.from_analysis import describe_file
from nurbsfold.cli import main


@pytest.fixture(scope="module")
def steps(built):
    """The folders with the surface STEP of the (c) basic and (b) basic tripods, from the CLI."""
    return {"tripod-c-basic": built.tripod_run("c", "basic"), "tripod-b-basic": built.tripod_run("b", "basic")}


def test_mirror_tripod_file_admits_all_three_methods(steps):
    d = describe_file(steps["tripod-c-basic"] / "tripod-c-basic-surface.step")
    assert len(d.creases) == 3 and all(c.planar for c in d.creases)
    assert advise(d).applicable == ("a", "b", "c")


def test_constructive_tripod_file_is_not_mirror(steps, capsys):
    d = describe_file(steps["tripod-b-basic"] / "tripod-b-basic-surface.step")
    assert len(d.creases) == 3 and not any(c.planar for c in d.creases)
    assert {("cylinder", "cone")} <= {tuple(sorted(s, reverse=True)) for c in d.creases for s in c.sides}
    advice = advise(d)
    assert "c" not in advice.applicable and "b" in advice.applicable
    assert main(["advise", str(steps["tripod-b-basic"] / "tripod-b-basic-surface.step")]) == 0
    text = capsys.readouterr().out
    assert "not planar" in text and "(c) mirror reflection: after a design change" in text
