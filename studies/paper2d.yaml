# test1 in 2D at the paper's own spacing (`make paper2d`): the built-in test1-2d (x-spacing
# 1/400, 20 rows across its y-period 0.05; 11,200 particles in equal spacing), at the settings
# of points 1 and 2 of the 2D answer (results/figures/2d/README.md): every scheme x layout x
# alpha_p {0, 0.3} at Mach ratio 2 (does the mass flux remove the blip at little L1 cost?) and
# 0.5 (is the n-scheme with equal spacing and no flux the best?), the paper's unlimited flux,
# the cfl step. Its 1D counterpart at the same spacing: studies/paper2d-1d.yaml. Format:
# docs/sweep.md.
name: paper2d
description: test1 in 2D at the paper's spacing 1/400 (20 rows), Mach ratio 2 and 0.5, every
  scheme x layout x alpha_p {0, 0.3}, the paper's mass flux, cfl step.
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
  timestep: cfl
groups:
- name: test1 in 2D at the paper's spacing, Mach ratio 2
  case: test1-2d
  t_end: 0.4
  axes:
    scheme: [m, n, v, traditional]
    layout: [equal-mass, equal-spacing]
    alpha_p: [0.0, 0.3]
    mach_ratio: [2.0]
- name: test1 in 2D at the paper's spacing, Mach ratio 0.5
  case: test1-2d
  t_end: 0.3
  axes:
    scheme: [m, n, v, traditional]
    layout: [equal-mass, equal-spacing]
    alpha_p: [0.0, 0.3]
    mach_ratio: [0.5]
