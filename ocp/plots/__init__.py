"""Figures of the library: trajectories (:mod:`.trajectories`) and wind fields
(:mod:`.wind`), each drawn on its own Agg canvas (no pyplot global state)."""
