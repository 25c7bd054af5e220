"""Feedback guidance through unknown microbursts (docs/guides/guidance.md):
the wind estimate a law can make from its own measurements (:mod:`.estimator`), how a
flown approach ended (:mod:`.outcome`), the classic laws (:mod:`.laws`), one law flown
in JSBSim from the trimmed approach (:mod:`.flight`), the seeded microburst draws
(:mod:`.draws`), the Monte Carlo statistics (:mod:`.statistics`), the NMPC law
(:mod:`.nmpc`) and the robust plan: one control history for several microbursts
(:mod:`.robust_plan`), its draws and start (:mod:`.robust`).
"""
