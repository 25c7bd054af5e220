"""Generators of documentation pages from the code and from study results: the key tables
of ``docs/scenario.md`` (:mod:`.scenario_tables`) and ``docs/comparison.md``
(:mod:`.comparison_page`).
"""
