# The 2D answer's own study (`make figures2d`), small enough for about 10 minutes on 2 cores:
# test1 (Mach ratio 0.5 and 2) and test2 extruded in y at x-spacing 0.01 (the paper's 1D 1/400 is
# 4x finer) with 16 rows: test1 every scheme x layout x alpha_p {0, 0.3}, test2 every scheme x
# alpha_p {0, 0.3, 1} in equal spacing (its equal-mass lattice needs a wider y-period than 0.16:
# the rarefied gas's h grows past period / (2 q_max)); the impact at spacing 0.04
# and Noh at 0.04 and 0.02 (refine 1, 2), equal spacing, alpha_p {0, 0.3}. Equal mass: the first
# region's lattice spacing is the 1D equal-mass spacing ratio (test1 0.8, test2 0.4) times the
# x-spacing, so m = rho (ratio spacing)^2. End times: the cases' own (test1 0.3 at Mach ratio 0.5). The 1D runs at the same spacing: studies/match1d.yaml.
name: figures2d
description: 'The 2D answer''s own small study: test1 and test2 in 2D, the impact
  and Noh, coarse.'
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
  timestep: cfl
cases:
  test1-2d-100:
    dimension: 2
    description: test1 extruded in y (periodic, width 0.16) at x-spacing 0.01
    materials:
      outer:
        eos: barotropic
        rho0: 1.0
        Ma: 1.0
      middle:
        eos: barotropic
        rho0: 0.25
        Ma: 2.0
    regions:
    - shape: rect
      x0: 0.0
      x1: 0.6
      y0: 0.0
      y1: 0.16
      material: outer
      rho: 1.0
      vx: 1.0
      vy: 0.0
    - shape: rect
      x0: 0.6
      x1: 0.8
      y0: 0.0
      y1: 0.16
      material: outer
      rho: 1.0
      vx: 0.0
      vy: 0.0
    - shape: rect
      x0: 0.8
      x1: 1.2
      y0: 0.0
      y1: 0.16
      material: middle
      rho: 0.25
      vx: 0.0
      vy: 0.0
    - shape: rect
      x0: 1.2
      x1: 1.4
      y0: 0.0
      y1: 0.16
      material: outer
      rho: 1.0
      vx: 0.0
      vy: 0.0
    t_end: 0.4
    spacing: 0.01
    mass: 6.4e-05
    width: 0.16
    boundaries:
      left: free
      right: free
      bottom: periodic
      top: periodic
    window:
      kind: planar
      x: null
    blip_interface: 0.8
    mach_material: middle
    t_end_by_mach:
    - - 0.5
      - 0.3
  test2-2d-100:
    dimension: 2
    description: test2 extruded in y (periodic, width 0.16) at x-spacing 0.01
    materials:
      gas:
        eos: ideal
        gamma: 1.6666666666666667
    regions:
    - shape: rect
      x0: -0.5
      x1: 0.5
      y0: 0.0
      y1: 0.16
      material: gas
      rho: 1.0
      P: 1.0
      vx: 0.0
      vy: 0.0
    - shape: rect
      x0: 0.5
      x1: 1.5
      y0: 0.0
      y1: 0.16
      material: gas
      rho: 0.1
      P: 0.1
      vx: 0.0
      vy: 0.0
    t_end: 0.2
    spacing: 0.01
    mass: 1.6e-05
    width: 0.16
    boundaries:
      left: free
      right: free
      bottom: periodic
      top: periodic
    window:
      kind: planar
      x:
      - 0.0
      - 1.0
    blip_interface: 0.5
  impact-2d-25:
    dimension: 2
    description: impact-2d at spacing 0.04 (the built-in's 1/200 is 8x finer)
    materials:
      aluminium:
        eos: polynomial
        rho0: 2.785
        K1: 0.791
        K2: 1.325
        K3: 0.8058
        B0: 2.03
        B1: 2.03
      light:
        eos: polynomial
        rho0: 0.696
        K1: 2.0
        K2: 3.0
        K3: 1.6
        B0: 4.0
        B1: 4.0
    regions:
    - shape: rect
      x0: 0.0
      x1: 0.6
      y0: -0.6
      y1: 0.6
      material: aluminium
      rho: 2.785
      vx: 0.5328
      vy: 0.0
      P: 0.0
    - shape: rect
      x0: 0.6
      x1: 0.8
      y0: -1.2
      y1: 1.2
      material: aluminium
      rho: 2.785
      vx: 0.0
      vy: 0.0
      P: 0.0
    - shape: rect
      x0: 0.8
      x1: 1.2
      y0: -1.2
      y1: 1.2
      material: light
      rho: 0.696
      vx: 0.0
      vy: 0.0
      P: 0.0
    - shape: rect
      x0: 1.2
      x1: 1.4
      y0: -1.2
      y1: 1.2
      material: aluminium
      rho: 2.785
      vx: 0.0
      vy: 0.0
      P: 0.0
    t_end: 0.3
    spacing: 0.04
    mass: 0.0011140000000000002
    boundaries:
      left: free
      right: free
      bottom: free
      top: free
    window:
      kind: axis
      band: 0.05
    blip_interface: 0.8
    units: cm-g-us
  noh-2d-25:
    dimension: 2
    description: noh-2d at spacing 0.04 (refine 1) and 0.02 (refine 2); the built-in's
      0.01 is refine 4
    materials:
      gas:
        eos: ideal
        gamma: 1.6666666666666667
    regions:
    - shape: disc
      cx: 0.0
      cy: 0.0
      r: 1.0
      material: gas
      rho: 1.0
      P: 1.0e-06
      v_radial: -1.0
    t_end: 0.6
    spacing: 0.04
    mass: 0.0016
    boundaries:
      left: free
      right: free
      bottom: free
      top: free
    window:
      kind: noh
      r_max: 0.35
groups:
- name: test1 in 2D, Mach ratio 2
  case: test1-2d-100
  axes:
    scheme: &id001
    - m
    - n
    - v
    - traditional
    layout: &id002
    - equal-mass
    - equal-spacing
    alpha_p:
    - 0.0
    - 0.3
    mach_ratio:
    - 2.0
  t_end: 0.4
- name: test1 in 2D, Mach ratio 0.5
  case: test1-2d-100
  axes:
    scheme: *id001
    layout: *id002
    alpha_p:
    - 0.0
    - 0.3
    mach_ratio:
    - 0.5
  t_end: 0.3
- name: test2 in 2D
  case: test2-2d-100
  axes:
    scheme: *id001
    alpha_p:
    - 0.0
    - 0.3
    - 1.0
  t_end: 0.2
  fixed:
    layout: equal-spacing
- name: impact in 2D
  case: impact-2d-25
  fixed:
    layout: equal-spacing
    snapshots: 7
  axes:
    scheme: *id001
    alpha_p:
    - 0.0
    - 0.3
  t_end: 0.3
- name: noh in 2D
  case: noh-2d-25
  fixed:
    layout: equal-spacing
  axes:
    scheme: *id001
    alpha_p:
    - 0.0
    - 0.3
    refine:
    - 1
    - 2
  t_end: 0.6
