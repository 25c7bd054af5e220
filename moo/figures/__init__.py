"""Figures of study records, each on its own Agg canvas: a run's fronts and histories
(:mod:`.runs`), a comparison's (:mod:`.comparison`), a report's trajectories
(:mod:`.report`), the survivability atlas (:mod:`.atlas`) and guided flights
(:mod:`.guidance`).
"""
