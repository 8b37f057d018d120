# The planar 2D cases (`make sweep2d`): the 1D tests extruded in y (pipeline/twod/cases.py), every
# scheme x layout x alpha_p {0, 0.3, 1}, alpha_e as in studies/sweep.yaml, timestep cfl. Format:
# docs/sweep.md; the 2D scores: docs/equations.md (metrics) and pipeline/twod/metrics.py.
#
# Resolution (docs/sweep.md, 2D studies): the cases below are the built-ins with a coarser spacing
# (and mass scaled by its square, so the equal-mass lattice keeps its ratio to the equal-spacing one)
# and 16 rows across the y-period, so that the whole of `make sweep2d` stays under 15 minutes on a
# 2-core machine. Matched 1D spacing: test1-2d-100 matches the 1D test1 at spacing 1/100 (the
# paper's 1/400 is refine 4 of it), test2-2d-50 test2 at 1/50 (1/400: refine 8), test3-2d-50
# test3 at 1/50 (the paper's 1/200: refine 4). Full resolution: the built-ins test1-2d, test2-2d,
# test3-2d (20 rows at the paper's spacing; docs/sweep.md gives their cost).
name: planar2d
description: Schemes x layouts x alpha_p on the planar 2D tests (test1-2d at Mach ratio 0.5 and 2, test2-2d
  and test3-2d with alpha_e), timestep cfl.
t_end: auto
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
  timestep: cfl
cases:
  test1-2d-100:
    dimension: 2
    description: "test1-2d at 4x its spacing, 16 rows (width 0.16): test1 extruded in y (periodic, width\
      \ 0.05): Isothermal impact into a three-layer structure (paper \xA73.1, Figs. 1-3)"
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
  test2-2d-50:
    dimension: 2
    description: "test2-2d at 8x its spacing, 16 rows (width 0.32): test2 extruded in y (periodic, width\
      \ 0.05): Shock tube, ideal gas gamma 5/3, density ratio 10 (paper \xA73.2, Fig. 4)"
    materials:
      gas:
        eos: ideal
        gamma: 1.6666666666666667
    regions:
    - shape: rect
      x0: -0.5
      x1: 0.5
      y0: 0.0
      y1: 0.32
      material: gas
      rho: 1.0
      P: 1.0
      vx: 0.0
      vy: 0.0
    - shape: rect
      x0: 0.5
      x1: 1.5
      y0: 0.0
      y1: 0.32
      material: gas
      rho: 0.1
      P: 0.1
      vx: 0.0
      vy: 0.0
    t_end: 0.2
    spacing: 0.02
    mass: 6.4e-05
    width: 0.32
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
  test3-2d-50:
    dimension: 2
    description: "test3-2d at 4x its spacing, 16 rows (width 0.32): test3 extruded in y (periodic, width\
      \ 0.05): Isentropic impact, polynomial EOS, aluminium and a light layer (paper \xA73.3, Figs. 5-6);\
      \ cm, g, us, Mbar"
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
      y0: 0.0
      y1: 0.32
      material: aluminium
      rho: 2.785
      P: 0.0
      vx: 0.5328
      vy: 0.0
    - shape: rect
      x0: 0.6
      x1: 0.8
      y0: 0.0
      y1: 0.32
      material: aluminium
      rho: 2.785
      P: 0.0
      vx: 0.0
      vy: 0.0
    - shape: rect
      x0: 0.8
      x1: 1.2
      y0: 0.0
      y1: 0.32
      material: light
      rho: 0.696
      P: 0.0
      vx: 0.0
      vy: 0.0
    - shape: rect
      x0: 1.2
      x1: 1.4
      y0: 0.0
      y1: 0.32
      material: aluminium
      rho: 2.785
      P: 0.0
      vx: 0.0
      vy: 0.0
    t_end: 0.3
    spacing: 0.02
    mass: 0.00027850000000000005
    width: 0.32
    boundaries:
      left: free
      right: free
      bottom: periodic
      top: periodic
    window:
      kind: planar
      x: null
    blip_interface: 0.8
    units: cm-g-us
groups:
- name: test1-2d mass flux against Mach ratio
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
    - 1.0
    mach_ratio:
    - 0.5
    - 2.0
- name: test2-2d mass flux against conduction
  case: test2-2d-50
  axes:
    scheme: *id001
    layout: *id002
    alpha_p:
    - 0.0
    - 0.3
    - 1.0
    alpha_e:
    - 0.0
    - 0.5
    - 1.0
    - 2.0
    - 4.0
- name: test3-2d mass flux against conduction
  case: test3-2d-50
  axes:
    scheme: *id001
    layout: *id002
    alpha_p:
    - 0.0
    - 0.3
    - 1.0
    alpha_e:
    - 0.0
    - 1.0
    - 4.0
