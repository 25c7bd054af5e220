"""Generators of documentation pages from the code and from study results: the key tables
of ``docs/reference/scenario.md`` (:mod:`.scenario_tables`) and ``docs/results/comparison.md``
(:mod:`.comparison_page`).
"""
