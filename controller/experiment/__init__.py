"""The seed paper's experiment: the lemniscate planned three ways, its metrics and figures.

``run_lemniscate(out_dir, period, speed)`` plans Bernoulli's lemniscate in the plane x = 420 mm
with the 316-vertex NURBS of the paper, with a 9-point spline and with a quintic baseline,
writes the trajectories, the metrics (Markdown and JSON) and the figures; ``controller experiment
lemniscate`` runs it from the command line. It uses the planner like any other client does.
"""
