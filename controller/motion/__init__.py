"""Pure motion math: rotations, NURBS curves, arc length, Slerp, S-curve and baseline profiles.

No robot and no I/O here; SI units; functions take one value or arrays of N.

- :mod:`~controller.motion.rotations`: RPY / matrices / quaternions; ``slerp``, ``nlerp``,
  ``slerp_derivatives``, ``angular_velocity``, ``quaternion_distance``
- :mod:`~controller.motion.nurbs`: ``NurbsCurve`` (evaluate, derivatives, curvature, length,
  param_at_length; ``from_control_points`` = the paper's mode, ``interpolate`` = through points)
- :mod:`~controller.motion.arclength`: the Chebyshev arc-length table and adaptive Simpson
- :mod:`~controller.motion.scurve`: ``plan_scurve`` / ``plan_scurve_batch`` (7 segments,
  v0/v1, ``stretch``), ``ScurveInfeasibleError`` lives in :mod:`controller.errors`
- :mod:`~controller.motion.baselines`: ``plan_quintic``, ``plan_trapezoid``
- :mod:`~controller.motion.lemniscate`: the paper's test path and its 316 control vertices
"""
