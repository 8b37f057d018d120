# The 2D impact (`make sweep2d`): an aluminium projectile into the layered plate of test3
# (pipeline/twod/cases.py), every scheme x layout x alpha_p {0, 0.3, 1} x alpha_e {0, 1},
# timestep cfl. Scored on the axis band |y| <= 0.05 at the last snapshot not after the release
# time 0.2684 us: with 7 snapshots (every 0.05 us to 0.3) that is t = 0.25 (pipeline/twod/metrics.py).
# t_end 0.3 is past the release time on purpose (the maps show the release); the sweep notes it.
#
# Resolution: impact-2d at spacing 1/40, 4 rows in the band (the built-in's 1/200 is 25x the
# particles and 5x the steps: a cluster's job, docs/sweep.md). Matched 1D spacing: test3 at 1/40.
name: impact2d
description: Schemes x layouts x alpha_p x alpha_e on the 2D impact, timestep cfl.
t_end: 0.3
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
  timestep: cfl
  snapshots: 7
cases:
  impact-2d-40:
    dimension: 2
    description: 'impact-2d at 5x its spacing: Aluminium projectile into a layered plate, polynomial EOS
      (test3 in 2D); cm, g, us, Mbar'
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
    spacing: 0.025
    mass: 0.00043515625000000005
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
groups:
- case: impact-2d-40
  axes:
    scheme:
    - m
    - n
    - v
    - traditional
    layout:
    - equal-mass
    - equal-spacing
    alpha_p:
    - 0.0
    - 0.3
    - 1.0
    alpha_e:
    - 0.0
    - 1.0
