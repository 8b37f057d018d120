# Elastic-plastic strength in 1D (`make strength`): the four schemes against the mass-flux
# coefficient alpha_p and the viscosity alpha_v, over three resolutions, with the CFL time step,
# on the two cases scored by the exact elastic-plastic impact: ep-piston (ExactPack's piston
# problem as two plates closing) and flyer-cu (a copper flyer onto copper). Both are one
# material at one density, so equal-mass and equal-spacing are the same layout (no layout axis).
# The cases: pipeline/oned/strength_cases.py; the exact solution and the scores: docs/exact.md,
# docs/equations.md (strength, metrics). Format: docs/sweep.md.
name: strength
description: >-
  Schemes x alpha_p {0, 0.3, 1} x alpha_v {0.5, 1} x refine {1, 2, 4} with timestep cfl on the
  elastic-plastic impacts ep-piston and flyer-cu.
fixed:
  timestep: cfl
case: [ep-piston, flyer-cu]
t_end: auto
axes:
  scheme: [m, n, v, traditional]
  alpha_p: [0.0, 0.3, 1.0]
  alpha_v: [0.5, 1.0]
  refine: [1, 2, 4]
