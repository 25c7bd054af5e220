"""Studies: what a ``landing-opt`` subcommand runs and writes into a run folder.

One module per study (``simulate``, ``solve``, ``robustness``, ``validate``, the
multiobjective ``runs`` with their ``report`` and ``pareto_solutions``); each is paired
with the parser of the same name in :mod:`moo.cli`.  The command line's wind-grid strings
of the atlas are parsed by :mod:`.wind_grid`.
"""
