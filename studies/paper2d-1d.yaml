# The 1D counterpart of studies/paper2d.yaml (`make paper2d`): the built-in test1 at the paper's
# spacing 1/400 with the same axes, the paper's mass flux and the 1D fixed step dt0 (as
# studies/match1d.yaml). test1 -> test1-2d is its 2D problem (pipeline/figures/answer2d.py).
# Format: docs/sweep.md.
name: paper2d-1d
description: The 1D counterpart of studies/paper2d.yaml at the paper's spacing (fixed dt0).
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
t_end: auto
case: test1
axes:
  scheme: [m, n, v, traditional]
  layout: [equal-mass, equal-spacing]
  alpha_p: [0.0, 0.3]
  mach_ratio: [0.5, 2.0]
