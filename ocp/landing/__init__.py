"""The landing approach as an optimal control problem: the problem (:mod:`.problem`), the
one recipe from a scenario to a built OCP (:mod:`.recipe`), solutions and re-simulation
(:mod:`.solution`), mesh refinement (:mod:`.refine`), the paper's design variables
(:mod:`.design`) and the flown envelope of a trajectory as aerodynamic-database inputs
(:mod:`.envelope`).  The GA methods' flights are :mod:`ocp.population`; the robust plan is
:mod:`ocp.guidance.robust_plan`.
"""
