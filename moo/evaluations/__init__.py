"""The work units of the studies, on the runtime (:mod:`moo.runtime`): what one evaluation
of a multiobjective run is (:mod:`.tasks`), the OCP evaluators (:mod:`.problems`), the
simulated GA evaluators (:mod:`.simulated`), which evaluator a kind uses
(:mod:`.evaluators`), the SQLite store of a run's evaluations (:mod:`.run_store`), the
guidance Monte Carlo's flights (:mod:`.guidance`) and the atlas's continuation lines
(:mod:`.atlas`).
"""
