"""JSBSim: the installed 737 read at run time as a symbolic aircraft, and the FDM
executive used as the exact aerodynamic source and the independent simulator.

The aircraft files are GPL and are read from the installed ``jsbsim`` package, never copied.
"""
