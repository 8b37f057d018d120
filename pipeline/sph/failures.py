"""The failure kinds of the Numba kernels: one code each, the same in every dimension.

A kernel returns ``OK`` or one of these codes with the slot of the first failing particle;
the solver of each dimension turns it into the run's one-line ``failure`` reason
(:func:`pipeline.oned.solver._reason` in 1D, :func:`pipeline.twod.solver._reason` in 2D). Codes are
never stored in a dataset (the reason string is); a 2D checkpoint holds the status slot of its
control array, which is ``OK`` whenever a checkpoint is written.

==================  ====  =================================================  =========
name                code  meaning                                            reached in
==================  ====  =================================================  =========
``OK``              0     no failure                                         1D, 2D
``NONFINITE``       1     a non-finite value (NaN or inf) in the state or    1D, 2D
                          a rate
``RHO_NONPOSITIVE`` 2     density ``rho <= 0``                               1D, 2D
``C2_NONPOSITIVE``  3     squared sound speed ``c^2 <= 0``                   1D, 2D
``ORDER_SWAP``      4     two particles swapped (1D keeps them sorted)       1D
``H_NONPOSITIVE``   5     smoothing length ``h <= 0`` (traditional)          1D, 2D
``WALL_CROSSED``    6     a particle reached or crossed a wall               1D, 2D
``PERIOD_SHORT``    7     a periodic period no longer exceeds ``2 q_max h``  1D, 2D
``DT_COLLAPSED``    8     the cfl step fell below ``DT_FLOOR`` of the time   1D
                          left to the next stop
``DT_INVALID``      9     the cfl step is not positive and finite            2D
==================  ====  =================================================  =========
"""

OK = 0
NONFINITE = 1
RHO_NONPOSITIVE = 2
C2_NONPOSITIVE = 3
ORDER_SWAP = 4
H_NONPOSITIVE = 5
#: a particle reached or crossed a wall (the failing slot: the particle)
WALL_CROSSED = 6
#: a periodic period no longer exceeds ``2 q_max h`` (1D: the particle with the largest h)
PERIOD_SHORT = 7
#: the cfl time step collapsed (below ``DT_FLOOR`` times the time to the next stop)
DT_COLLAPSED = 8
#: the cfl time step is not positive and finite (no failing particle)
DT_INVALID = 9

#: ``code -> (name, what)``: the table above (``what`` is the start of a 2D reason)
FAILURES = {
    NONFINITE: ("NONFINITE", "non-finite value (NaN or inf)"),
    RHO_NONPOSITIVE: ("RHO_NONPOSITIVE", "density rho <= 0"),
    C2_NONPOSITIVE: ("C2_NONPOSITIVE", "squared sound speed c^2 <= 0"),
    ORDER_SWAP: ("ORDER_SWAP", "particle order violated"),
    H_NONPOSITIVE: ("H_NONPOSITIVE", "smoothing length h <= 0"),
    WALL_CROSSED: ("WALL_CROSSED", "particle crossed a wall"),
    PERIOD_SHORT: ("PERIOD_SHORT", "periodic period does not exceed 2 q_max h"),
    DT_COLLAPSED: ("DT_COLLAPSED", "cfl time step collapsed"),
    DT_INVALID: ("DT_INVALID", "CFL time step not positive and finite"),
}


def what(code: int) -> str:
    """The short description of failure ``code`` (``kernel status N`` for an unknown code)."""
    return FAILURES[code][1] if code in FAILURES else f"kernel status {code}"
