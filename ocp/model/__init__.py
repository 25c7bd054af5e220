"""The flight model: atmosphere, symbolic backend, wind fields, aircraft, equations of
motion, trim, simulation, trajectories and the objectives J and acc_max.

Everything here evaluates on floats, NumPy arrays and CasADi symbols alike; nothing here
knows about optimal control, run folders or the command line.  Add a wind model in
:mod:`ocp.model.wind_models`, an aircraft through :mod:`ocp.model.aircraft`.
"""
