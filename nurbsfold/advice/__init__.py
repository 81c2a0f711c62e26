"""Advice on models: which design method can make a model (:mod:`.advisor`), the advisor's
description of an analysed file (:mod:`.from_analysis`), and the comparison of the three methods on
the tripod and the gallery (:mod:`.compare`)."""

#: The gallery models of ``examples/`` the advisor and the comparison know by name (here, light, for
#: the command line's ``--help``; :func:`nurbsfold.advice.compare.gallery_model` builds them).
GALLERY = ("kissing_cones", "taijitu", "bud", "wave_mirror", "huffman_torsion", "pleated_warning")
