"""Landing flights outside the OCP, for the genetic-algorithm methods: the control
encodings of their designs (the paper's fixed control, :mod:`.fixed_control`; knots under
the OCP's rate limits, :mod:`.knots`), a population flown by one compiled RK4 map
(:mod:`.simulator`) and scored by the landing problem's own J, acc_max and constraints
(:mod:`.scoring`).
"""
