"""The two-dimensional (planar ``x, y``) solver's Python layer.

The pure Numba kernels are in :mod:`pipeline.sph2d`; this package holds the particle state,
layouts, the 2D cases, their exact solutions and the time loop, and is chosen through
:mod:`pipeline.registry` for cases with ``dimension: 2``.
"""
