"""Measures of fronts, on plain arrays: dominance, normalization, hypervolume and IGD
(:mod:`.fronts`), variance-based sensitivities of the objectives (:mod:`.sensitivity`).
"""
