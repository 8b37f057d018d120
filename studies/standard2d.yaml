# The 2D standard problems with exact solutions (`make standard2d`): every scheme against the
# mass-flux coefficient alpha_p and the conduction coefficient alpha_e, CFL time step, on
# the cylindrical Sedov-Taylor blast, the Gresho-Chan vortex, Saitoh and Makino's square (in both
# lattice layouts: its density contrast 4 makes them differ) and Noh's implosion. Sedov, Gresho
# and Noh have one density, where the equal-mass and equal-spacing lattices are the same
# particles, so they run in one layout. The cases: pipeline/twod/cases.py; their exact solutions
# and scores: docs/equations.md (2D standard problems), docs/datasets.md. Format: docs/sweep.md.
#
# Cost: 120 runs, about 1.5e8 particle-steps. Sedov's hot centre costs more per particle-step
# than the others (its particles' h grows 3x as the centre empties: 10x the neighbours, and the
# neighbour list is rebuilt every second step), so it runs at spacing 0.04.
name: standard2d
description: Schemes x layouts x alpha_p {0, 0.3, 1} x alpha_e {0, 1} with timestep cfl on the 2D standard
  problems.
fixed:
  timestep: cfl
cases:
  sedov-2d-25:
    dimension: 2
    description: sedov-2d at spacing 0.04 (2,500 particles; the built-in's 0.01 is 4x finer), the energy
      in |x|, |y| < 0.08
    materials:
      gas:
        eos: ideal
        gamma: 1.4
    regions:
    - shape: rect
      x0: -1.0
      x1: 1.0
      y0: -1.0
      y1: 1.0
      material: gas
      rho: 1.0
      e: 2.5000000000000006e-06
    - shape: rect
      x0: -0.08
      x1: 0.08
      y0: -0.08
      y1: 0.08
      material: gas
      rho: 1.0
      e: 12.1623853125
    t_end: 1.0
    spacing: 0.04
    mass: 0.0016
    boundaries:
      left: periodic
      right: periodic
      bottom: periodic
      top: periodic
    window:
      kind: sedov
      r_factor: 1.1
  gresho-2d-50:
    dimension: 2
    description: gresho-2d at spacing 0.02 (2,500 particles; the built-in's 0.01 is 2x finer)
    materials:
      gas:
        eos: ideal
        gamma: 1.6666666666666667
    regions:
    - shape: rect
      x0: -0.5
      x1: 0.5
      y0: -0.5
      y1: 0.5
      material: gas
      rho: 1.0
      P: 5.0
      profile: gresho
    t_end: 1.0
    spacing: 0.02
    mass: 0.0004
    boundaries:
      left: periodic
      right: periodic
      bottom: periodic
      top: periodic
    window:
      kind: gresho
      r_max: 0.5
  square-2d-48:
    dimension: 2
    description: square-2d at spacing 1/48 (2,304 particles equal spacing, 4,032 equal mass), t_end 1
      (2 sound crossings)
    materials:
      gas:
        eos: ideal
        gamma: 1.6666666666666667
    regions:
    - shape: rect
      x0: -0.5
      x1: 0.5
      y0: -0.5
      y1: 0.5
      material: gas
      rho: 1.0
      P: 2.5
      vx: 0.0
      vy: 0.0
    - shape: rect
      x0: -0.25
      x1: 0.25
      y0: -0.25
      y1: 0.25
      material: gas
      rho: 4.0
      P: 2.5
      vx: 0.0
      vy: 0.0
    t_end: 1.0
    spacing: 0.020833333333333332
    mass: 0.00043402777777777775
    boundaries:
      left: periodic
      right: periodic
      bottom: periodic
      top: periodic
    window:
      kind: square
      band: 0.05
  noh-2d-40:
    dimension: 2
    description: noh-2d at spacing 0.025 (about 5,000 particles; the built-in's 0.01 is 2.5x finer)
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
    spacing: 0.025
    mass: 0.0006250000000000001
    boundaries:
      left: free
      right: free
      bottom: free
      top: free
    window:
      kind: noh
      r_max: 0.35
groups:
- name: Sedov-Taylor blast
  case: sedov-2d-25
  t_end: auto
  fixed:
    layout: equal-spacing
  axes:
    scheme: &id001
    - m
    - n
    - v
    - traditional
    alpha_p: &id002
    - 0.0
    - 0.3
    - 1.0
    alpha_e: &id003
    - 0.0
    - 1.0
- name: Gresho-Chan vortex
  case: gresho-2d-50
  t_end: auto
  fixed:
    layout: equal-spacing
  axes:
    scheme: *id001
    alpha_p: *id002
    alpha_e: *id003
- name: Saitoh-Makino square
  case: square-2d-48
  t_end: auto
  axes:
    scheme: *id001
    layout:
    - equal-mass
    - equal-spacing
    alpha_p: *id002
    alpha_e: *id003
- name: Noh's implosion
  case: noh-2d-40
  t_end: auto
  fixed:
    layout: equal-spacing
  axes:
    scheme: *id001
    alpha_p: *id002
    alpha_e: *id003
