# The exact configurations of the paper's Figs. 1-6 (paper §3) and of the figures beyond the
# paper (docs/aggregate.md): the only place they are written. `make figures` runs this study
# into results/paper and then `pipeline figures` draws results/figures/. The figures find each
# run by its group's name and its values on the group's axes (pipeline/figures/store.py,
# PAPER_RUNS); tests/test_figures.py checks that every one of them names exactly one run.
#
# Integrator: Figs. 1-6 use the paper's own time integration (`paper`: eqs. 28-31 as printed,
# both half kicks with the rates at step k), which matters for the conservation of Fig. 6;
# `kdk` (kick-drift-kick leapfrog) is compared in "beyond (b)".
# End times are the paper's: test1 0.4 (0.3 for Fig. 3's Mach ratio 0.5), test2 0.2, test3 0.3.
# Dissipation defaults are the paper's: alpha_v 1, beta_v 2; the paper's beta = 0 for the
# conduction of Fig. 4 has no counterpart (our conduction, docs/equations.md, artificial dissipation, has no beta).
name: paper
description: >-
  The paper's Figs. 1-6 (test1 m/n/v schemes and layouts with and without mass flux, test1 at
  Mach ratio 0.5, the test2 shock tube, test3 polynomial-EOS impact and its conservation), and
  beyond the paper: traditional vs m-scheme momentum (and the non-conservative own-h variant of
  the traditional scheme), paper vs kdk integrator energy drift.
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
  integrator: paper
groups:
  # Fig. 1: test1 m-scheme, equal mass (top) and equal spacing (bottom); insets alpha_p 0
  - name: fig1
    case: test1
    t_end: 0.4
    fixed:
      scheme: m
    axes:
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.3]
  # Fig. 2: test1 n-scheme and v-scheme, equal spacing
  - name: fig2
    case: test1
    t_end: 0.4
    fixed:
      layout: equal-spacing
      alpha_p: 0.3
    axes:
      scheme: [n, v]
  # Fig. 3 top: test1 Mach ratio 0.5, m-scheme equal mass; inset alpha_p 0
  - name: fig3-top
    case: test1
    t_end: 0.3
    fixed:
      mach_ratio: 0.5
      scheme: m
      layout: equal-mass
    axes:
      alpha_p: [0.0, 0.3]
  # Fig. 3 bottom: test1 Mach ratio 0.5, n-scheme equal spacing
  - name: fig3-bottom
    case: test1
    t_end: 0.3
    fixed:
      mach_ratio: 0.5
      scheme: n
      layout: equal-spacing
      alpha_p: 0.3
  # Fig. 4: test2 m-scheme equal mass; inset n-scheme equal spacing
  - name: fig4
    case: test2
    t_end: 0.2
    fixed:
      alpha_p: 0.3
      alpha_e: 0.5
    zip:
      scheme: [m, n]
      layout: [equal-mass, equal-spacing]
  # Figs. 5 and 6: test3 n-scheme equal spacing, with and without mass flux
  - name: fig5
    case: test3
    t_end: 0.3
    fixed:
      scheme: n
      layout: equal-spacing
      alpha_e: 4.0
    axes:
      alpha_p: [0.0, 0.3]
  # Fig. 5 inset: test3 m-scheme equal mass
  - name: fig5-inset-m
    case: test3
    t_end: 0.3
    fixed:
      scheme: m
      layout: equal-mass
      alpha_p: 0.3
      alpha_e: 4.0
  # Beyond (a): test1 traditional scheme (compare Fig. 1 m-scheme runs)
  - name: beyond-a-traditional
    case: test1
    t_end: 0.4
    fixed:
      scheme: traditional
      alpha_p: 0.3
    axes:
      layout: [equal-mass, equal-spacing]
  # Beyond (a): traditional scheme with the gradient at the mean smoothing length
  - name: beyond-a-hbar
    case: test1
    t_end: 0.4
    fixed:
      scheme: traditional
      layout: equal-spacing
      alpha_p: 0.3
      gradient_average: hbar
  # NOT a momentum-conserving scheme: each particle's own h in its own equations (gradient_average: own,
  # docs/solver.md), the common non-conservative "gather" form; the only variant that could give
  # the paper's 0.2 % momentum variation. Same settings as the traditional runs above, plus kdk
  # and refine 2, 4 (dt = dt0/refine) to show that the loss does not fall with resolution.
  # Beyond (a): traditional scheme with each particle's own h (not momentum-conserving)
  - name: beyond-a-own
    case: test1
    t_end: 0.4
    fixed:
      scheme: traditional
      alpha_p: 0.3
      gradient_average: own
    axes:
      layout: [equal-mass, equal-spacing]
      integrator: [paper, kdk]
      refine: [1, 2, 4]
  # Beyond (b): test3 Fig. 5 run, paper and kdk integrators, dt0 and dt0/2
  - name: beyond-b-test3
    case: test3
    t_end: 0.3
    fixed:
      scheme: n
      layout: equal-spacing
      alpha_p: 0.3
      alpha_e: 4.0
    axes:
      integrator: [kdk, paper]
      dt0: [5.0e-5, 1.0e-4]
  # Beyond (b): test1 Fig. 1 top run, paper and kdk integrators, dt0 and dt0/2
  - name: beyond-b-test1
    case: test1
    t_end: 0.4
    fixed:
      scheme: m
      layout: equal-mass
      alpha_p: 0.3
    axes:
      integrator: [kdk, paper]
      dt0: [5.0e-5, 1.0e-4]
