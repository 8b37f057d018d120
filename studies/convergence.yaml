# Convergence study (`make convergence`): refine = 1, 2, 4, 8 (particle count x refine, dt0 /
# refine) for the best settings of each case and scheme, chosen from the physics and the paper
# rather than from a sweep (docs/aggregate.md, "Convergence"):
#
# - layout: the m-scheme and the traditional scheme with equal-mass particles (their density
#   estimate sum_j m_j W_ij is exact for a uniform equal-mass lattice and the paper's Figs. 1, 4
#   show the flattest contact pressure with it); the n- and v-schemes with equal spacing (the
#   layout they were derived for: n counts neighbours, v sums volumes, both uniform then).
# - alpha_p = 0.3: the paper's optimum (§2.4.1). Without mass flux the interface spike is a
#   relative overshoot that does not shrink with resolution and would mask the order.
# - alpha_e: 0 for test1 (barotropic: e does not enter the pressure), 0.5 for the test2 shock
#   tube (the paper's Fig. 4, needed at the contact of an ideal gas), 4.0 for test3 (the paper's
#   Fig. 5, needed for the impact-site energy blip). Conduction scales with h, so it vanishes
#   with refinement and does not limit the order.
# - integrator kdk (second order in time; dt falls with refine, so time error is not limiting).
# - t_end auto: the case's end time, capped where the exact solution stops holding.
#
# Expected orders: L1 of a solution with shocks and contacts converges at most at first order.
name: convergence
description: >-
  L1 convergence over refine 1, 2, 4, 8 for the best settings per case and scheme (m and
  traditional with equal mass, n and v with equal spacing; alpha_p 0.3; alpha_e 0 / 0.5 / 4).
t_end: auto
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
  integrator: kdk
  alpha_p: 0.3
groups:
  - name: test1 equal-mass
    case: test1
    fixed:
      alpha_e: 0.0
      layout: equal-mass
    axes:
      scheme: [m, traditional]
      refine: [1, 2, 4, 8]
  - name: test1 equal-spacing
    case: test1
    fixed:
      alpha_e: 0.0
      layout: equal-spacing
    axes:
      scheme: [n, v]
      refine: [1, 2, 4, 8]
  - name: test2 equal-mass
    case: test2
    fixed:
      alpha_e: 0.5
      layout: equal-mass
    axes:
      scheme: [m, traditional]
      refine: [1, 2, 4, 8]
  - name: test2 equal-spacing
    case: test2
    fixed:
      alpha_e: 0.5
      layout: equal-spacing
    axes:
      scheme: [n, v]
      refine: [1, 2, 4, 8]
  - name: test3 equal-mass
    case: test3
    fixed:
      alpha_e: 4.0
      layout: equal-mass
    axes:
      scheme: [m, traditional]
      refine: [1, 2, 4, 8]
  - name: test3 equal-spacing
    case: test3
    fixed:
      alpha_e: 4.0
      layout: equal-spacing
    axes:
      scheme: [n, v]
      refine: [1, 2, 4, 8]
