"""Advice on models: which design method can make a model (:mod:`.advisor`), the advisor's
description of an analysed file (:mod:`.from_analysis`), and the comparison of the three methods on
the tripod and the gallery (:mod:`.compare`)."""
