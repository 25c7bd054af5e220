"""The methods of a multiobjective run: the registry (:mod:`.registry`), what a driver is
given (:mod:`.driver`), NSGA-II by ask-and-tell (:mod:`.nsga2`), the paper's
Kriging-assisted GA (:mod:`.baseline`), the anchors of a front (:mod:`.anchors`), the exact
front (:mod:`.exact_front`) and the sweeps at fixed initial conditions (:mod:`.sweep`).
"""
