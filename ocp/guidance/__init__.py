"""Feedback guidance through unknown microbursts (issue 14): the wind estimate a law can
make from its own measurements (:mod:`.estimator`) and how a flown approach ended
(:mod:`.outcome`).
"""
