"""Feedback guidance through unknown microbursts (docs/guidance.md):
the wind estimate a law can make from its own measurements (:mod:`.estimator`), how a
flown approach ended (:mod:`.outcome`), the classic laws (:mod:`.laws`), one law flown
in JSBSim from the trimmed approach (:mod:`.flight`), the seeded microburst draws
(:mod:`.draws`), the Monte Carlo statistics (:mod:`.statistics`) and the NMPC law
(:mod:`.nmpc`).
"""
