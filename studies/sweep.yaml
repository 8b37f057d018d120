# The default study (`make sweep`): every scheme and layout against the mass-flux coefficient
# alpha_p, on test1 also against the middle layer's Mach ratio, on test2 and test3 also against
# the conduction coefficient alpha_e. Format: docs/sweep.md.
#
# t_end auto: the case's own end time where the paper ran that mach_ratio (test1: 0.4 at the
# case's own Ma 2, 0.3 at 0.5; test2 0.2; test3 0.3), otherwise the latest time the exact
# solution holds, capped at t_end_cap; never beyond the exact solution's validity.
name: sweep
description: >-
  Schemes x layouts x alpha_p on the paper's three tests, with mach_ratio (test1) and
  alpha_e (test2, test3).
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
t_end: auto
t_end_cap: 0.4
groups:
  - name: test1 mass flux against Mach ratio
    case: test1
    axes:
      scheme: [m, n, v, traditional]
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.1, 0.3, 0.6, 1.0]
      mach_ratio: [0.5, 1.0, 2.0, 4.0]
  - name: test2 mass flux against conduction
    case: test2
    axes:
      scheme: [m, n, v, traditional]
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.3, 1.0]
      alpha_e: [0.0, 0.5, 1.0, 2.0, 4.0]
  - name: test3 mass flux against conduction
    case: test3
    axes:
      scheme: [m, n, v, traditional]
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.3]
      alpha_e: [0.0, 1.0, 4.0]
