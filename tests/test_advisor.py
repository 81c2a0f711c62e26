"""The method advisor: its verdicts on the tripods of the three methods
and on the gallery, with their reasons, and its rules on hand-made descriptions."""

from __future__ import annotations

import json

import pytest

from nurbsfold.advice.advisor import CreaseInfo, ModelDescription, _has_cycle, advise, describe
from nurbsfold.cli import main
from nurbsfold.advice.compare import gallery_model, tripod_model
from nurbsfold.errors import GeometryError, InputError


@pytest.fixture(scope="module")
def tripods():
    """Every tripod the three methods allow ((a) at a low resolution: its verdicts do not depend
    on it)."""
    out = {f"b-{v}": tripod_model(f"b-{v}") for v in ("basic", "plane", "straight")}
    out.update({f"c-{v}": tripod_model(f"c-{v}") for v in ("basic", "plane")})
    out.update({f"a-{v}": tripod_model(f"a-{v}", resolution=4) for v in ("basic", "plane", "straight")})
    return out


@pytest.fixture(scope="module")
def advice(tripods):
    return {k: advise(m) for k, m in tripods.items()}


# ------------------------------------------------------------------ the tripods (Figure 8)
@pytest.mark.parametrize("method", ["a", "b"])
@pytest.mark.parametrize("variant", ["basic", "plane", "straight"])
def test_tripod_of_a_and_b_is_made_by_a_and_b(advice, method, variant):
    adv = advice[f"{method}-{variant}"]
    assert adv.applicable == ("a", "b")
    c = adv.model["c"]
    # every crease is curved and leaves the plane: (b) made it between a cylinder and a cone
    assert len(adv.description.creases) == 3
    for info, verdicts in adv.creases:
        assert info.curved and not info.planar and info.planarity > 1e-7
        assert ("cylinder", "cone") in info.sides and ("plane", "plane") in info.sides
        assert verdicts["a"].applies and verdicts["b"].applies and not verdicts["c"].applies
    assert sum("not planar" in r for r in c.reasons) == 3
    assert "hexagonal top" in " ".join(c.changes) and "--method c" in " ".join(c.changes)


def test_the_basic_and_plane_variants_can_be_made_by_c(advice):
    for method in ("a", "b"):
        basic, plane, straight = (advice[f"{method}-{v}"].model["c"] for v in ("basic", "plane", "straight"))
        # with planar creases: a hexagonal top; the plane variant's boundary trimmed by the ground
        assert basic.possible and not basic.blocked and plane.possible and not plane.blocked
        assert not straight.possible                          # a requirement of the design stops it
        assert not any("one plane" in r or "straight lines" in r for r in plane.reasons)
        assert "--variant plane" in plane.changes[0]
        assert any("straight lines between the ends of a curved crease" in r and "no curved crease" in r
                   for r in straight.reasons)
        assert "drop the straight boundary" in straight.changes[0]
        assert "basic and plane variants" in straight.changes[0]
        assert not any("one plane" in r or "straight" in r for r in basic.reasons)


def test_boundary_flags_are_measured(advice):
    for method in ("a", "b"):
        d = {v: advice[f"{method}-{v}"].description for v in ("basic", "plane", "straight")}
        assert (d["basic"].straight_boundary, d["basic"].planar_boundary) == (False, False)
        assert (d["plane"].straight_boundary, d["plane"].planar_boundary) == (False, True)
        assert (d["straight"].straight_boundary, d["straight"].planar_boundary) == (True, True)
        assert not any(x.cycle for x in d.values())
        assert all(x.design == "tripod" for x in d.values())
    assert advice["a-basic"].description.representation == "mesh"
    assert advice["b-basic"].description.representation == "smooth NURBS"


def test_tripod_of_c_is_made_by_all_three(advice, tripods):
    plane = advice["c-plane"]           # its boundary in the ground plane, measured, and still (c)
    assert plane.applicable == ("a", "b", "c")
    assert plane.description.planar_boundary and not plane.description.straight_boundary
    assert all(c.planar and c.planarity < 1e-12 for c in plane.description.creases)
    adv = advice["c-basic"]
    assert adv.applicable == ("a", "b", "c")
    d = adv.description
    assert not (d.cycle or d.straight_boundary or d.planar_boundary)
    # three creases, each a straight segment across the top and two plane curves on the legs
    assert len(d.creases) == 3 and all(len(c.pieces) == 3 for c in d.creases)
    assert all(c.planar and c.curved and c.planarity < 1e-12 for c in d.creases)
    assert {s for c in d.creases for s in c.sides} == {("plane", "plane"), ("cylinder", "cylinder")}
    # the sheet is a triangle in the flat pattern, but its sides are curved on the legs in 3D
    assert len(tripods["c-basic"].creases) == 9


def test_refused_tripod_of_c_names_the_reason():
    with pytest.raises(GeometryError, match="planar preliminary surface"):
        tripod_model("c-straight")
    with pytest.raises(InputError, match="METHOD-VARIANT"):
        tripod_model("d-basic")


# ------------------------------------------------------------------------ the gallery
@pytest.fixture(scope="module")
def gallery():
    return {name: advise(gallery_model(name)) for name in
            ("kissing_cones", "taijitu", "bud", "wave_mirror", "huffman_torsion", "pleated_warning")}


def test_huffman_torsion_only_by_a(gallery):
    adv = gallery["huffman_torsion"]
    assert adv.applicable == ("a",)
    (info, _), = adv.creases
    assert info.sides == (("tangent", "tangent"),) and not info.planar and info.planarity > 1e-3
    assert "neither side is one" in adv.model["b"].reasons[0]
    assert "approximate one side" in adv.model["b"].changes[0]
    assert "not planar" in adv.model["c"].reasons[0]


def test_kissing_cones_by_all_three(gallery):
    # cones mirrored across planar creases: the mirror image of a cone is a cone, so (b) can
    # generate each flap (apex mirrored), (c) reflects it exactly
    adv = gallery["kissing_cones"]
    assert adv.applicable == ("a", "b", "c")
    d = adv.description
    assert len(d.creases) == 2                       # one per plane, across both cones of the band
    assert all(c.planar and c.sides == (("cone", "cone"),) * 2 for c in d.creases)


def test_taijitu_by_a_and_c(gallery):
    # planar creases between tangent developables: (c) yes; (b) would have to approximate a side
    adv = gallery["taijitu"]
    assert adv.applicable == ("a", "c")
    assert all(c.planar and c.sides == (("tangent", "tangent"),) for c in adv.description.creases)
    assert len(adv.model["b"].reasons) == 2 and adv.model["b"].possible


def test_bud_and_wave(gallery):
    bud = gallery["bud"]
    assert bud.applicable == ("a", "b")               # creases with torsion between cylinders
    planar = sorted(c.planar for c in bud.description.creases)
    assert planar == [False, False, True]            # the mirrored edge is planar
    assert gallery["wave_mirror"].applicable == ("a", "b", "c")


def test_pleated_mesh_is_flagged(gallery):
    adv = gallery["pleated_warning"]
    assert adv.description.creases == () and adv.applicable == ("a", "b", "c")
    assert any("pleats" in n for n in adv.description.notes)
    assert "note:" in adv.text()


# ------------------------------------------------------------------------------ rules
def _one(*sides, planar=True, curved=True, **kw):
    return ModelDescription("m", (CreaseInfo("c", sides, planar, curved),), **kw)


def test_rules_on_descriptions():
    assert advise(_one("cylinder", "tangent", planar=False)).applicable == ("a", "b")
    assert advise(_one("general", "general")).applicable == ("a", "c")
    cyc = advise(_one("cone", "cone", cycle=True))
    assert cyc.applicable == ("a", "c") and "cycle" in cyc.model["b"].reasons[0]
    nd = advise(_one("nondevelopable", "plane"))
    assert nd.applicable == ("a",) and "not developable" in nd.model["c"].reasons[0]
    # a straight boundary blocks (c) only with a curved crease
    assert advise(_one("plane", "plane", curved=False, straight_boundary=True)).applicable == ("a", "b", "c")
    blocked = advise(_one("cone", "cone", straight_boundary=True)).model["c"]
    assert not blocked.applies and blocked.blocked and blocked.changes == ("drop the straight boundary",)
    assert advise(ModelDescription("flat")).applicable == ("a", "b", "c")
    assert "isometry enforcement" in advise(_one("cone", "cone")).text()
    assert json.loads(json.dumps(cyc.as_dict()))["applicable"] == ["a", "c"]


def test_crease_info_checks_its_sides():
    assert CreaseInfo("c", ("cone", "plane"), True).sides == (("cone", "plane"),)
    with pytest.raises(InputError, match="sides"):
        CreaseInfo("c", ("cone", "sphere"), True)
    with pytest.raises(InputError, match="FoldedModel or a MeshModel"):
        describe(42)


def test_cycles_of_surfaces():
    assert _has_cycle(3, [], [(0, 1), (1, 2), (2, 0)])             # three panels around a vertex
    assert not _has_cycle(4, [], [(0, 1), (1, 2), (1, 3)])
    assert not _has_cycle(3, [], [(0, 1), (0, 1), (1, 2)])         # two creases between the same pair
    assert _has_cycle(4, [(0, 1)], [(1, 2), (2, 3), (3, 0)])       # closed through a smooth seam
    assert not _has_cycle(4, [(2, 3)], [(0, 2), (1, 3)])


# ------------------------------------------------------------------------------- CLI
def test_cli_advise(capsys, monkeypatch, tmp_path, tripods):
    assert main(["advise", "--tripod", "b-straight"]) == 0
    out = capsys.readouterr().out
    assert "methods that apply: (a), (b)" in out and "(c) mirror reflection: no" in out
    # the creases counted as the build counts them (its model's creases), in their chains
    built = len(tripods["b-straight"].creases)
    assert built == 9 and f"; {built} creases in 3 chains" in out.splitlines()[0]
    assert out.count("(a chain of 3 creases)") == 3
    assert main(["advise", "--example", "taijitu", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["applicable"] == ["a", "c"]
    for argv, words in ((["advise", str(tmp_path / "x.step")], "x.step"),
                        (["advise", "--tripod", "c-straight"], "planar preliminary surface"),
                        (["advise"], "exactly one of")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("nurbsfold: error: ") and words in err
