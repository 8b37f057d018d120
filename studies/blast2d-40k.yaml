# The 2D blast acceptance of the mass-flux limiter (issue 19): the built-in cylindrical
# Sedov-Taylor blast `sedov-2d` (spacing 0.01, 40,000 particles, shock at R = 0.75 at t = 1)
# for every scheme at the default alpha_p 0.3 with the limited mass flux (the default), the
# acceptance runs, then the same at alpha_p 0 (no flux) and with the paper's unlimited flux
# for comparison. Scored by sedov_shock_radius_error and sedov_shock_offset_h (the target:
# |offset| <= 2 h) and the L1 errors on r <= 1.1 R (docs/equations.md, 2D standard problems).
# Cost: tens of minutes per run on one core (Sedov's hot centre; docs/sweep.md).
name: blast2d-40k
description: Schemes x (alpha_p 0.3 limited, alpha_p 0, alpha_p 0.3 paper) on sedov-2d at 40,000 particles, timestep cfl.
t_end: auto
fixed:
  timestep: cfl
  layout: equal-spacing
groups:
- name: acceptance (alpha_p 0.3, limited flux)
  case: sedov-2d
  fixed:
    alpha_p: 0.3
    mass_flux: limited
  axes:
    scheme: [m, n, v, traditional]
- name: without the mass flux
  case: sedov-2d
  fixed:
    alpha_p: 0.0
  axes:
    scheme: [m, n, v, traditional]
- name: the paper's unlimited flux
  case: sedov-2d
  fixed:
    alpha_p: 0.3
    mass_flux: paper
  axes:
    scheme: [m, n, v, traditional]
