# A study of a few seconds (`make smoke`, and the sweep tests): test1 to t = 0.02 with two
# schemes and two mass-flux coefficients. Format: docs/sweep.md.
name: smoke
description: test1 at a short end time, m and n schemes, with and without mass flux.
case: test1
t_end: 0.02
fixed:
  layout: equal-spacing
  mass_flux: paper           # the paper's unlimited flux (the golden fixture holds this study)
axes:
  scheme: [m, n]
  alpha_p: [0.0, 0.3]
