"""Generic optimal control: the problem statement (:mod:`ocp.solver.problem`), the
direct-collocation NLP builder with IPOPT (:mod:`ocp.solver.nlp`), its JIT object cache
(:mod:`ocp.solver.jit_cache`) and the transcriptions (:mod:`ocp.solver.collocation`).

Nothing here knows about aircraft or landings; add a transcription in ``collocation/``.
"""
