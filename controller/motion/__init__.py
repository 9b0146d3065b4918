"""Pure motion math: rotations, NURBS curves, arc length, Slerp, S-curve and baseline profiles.

No robot and no I/O here; SI units; functions take one value or arrays of N.
"""
