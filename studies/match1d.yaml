# The 1D counterparts of studies/figures2d.yaml (`make figures2d`) at its x-spacing 0.01 and
# equal-mass spacing ratios (test1 0.8, test2 0.4: the built-ins' own), the same axes, with the
# 1D fixed step dt0 (1D has no cfl step yet). A case name with -2d inserted after its base
# (test1-100 -> test1-2d-100) is its 2D counterpart (pipeline/figures/answer2d.py).
name: match1d
description: The 1D counterparts of studies/figures2d.yaml at its spacing (fixed dt0).
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
t_end: auto
cases:
  test1-100:
    description: test1 at spacing 0.01 (the 2D study's x-spacing; equal-mass spacing
      ratio 0.8 as in 2D)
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
    - x0: 0.0
      x1: 0.6
      material: outer
      rho: 1.0
      v: 1.0
    - x0: 0.6
      x1: 0.8
      material: outer
      rho: 1.0
    - x0: 0.8
      x1: 1.2
      material: middle
      rho: 0.25
    - x0: 1.2
      x1: 1.4
      material: outer
      rho: 1.0
    t_end: 0.4
    t_end_by_mach:
    - - 0.5
      - 0.3
    spacing: 0.01
    mass: 0.008
    window: null
    blip_interface: 0.8
    mach_material: middle
  test2-100:
    description: test2 at spacing 0.01 (the 2D study's x-spacing; equal-mass spacing
      ratio 0.4 as in 2D)
    materials:
      gas:
        eos: ideal
        gamma: 1.6666666666666667
    regions:
    - x0: -0.5
      x1: 0.5
      material: gas
      rho: 1.0
      P: 1.0
    - x0: 0.5
      x1: 1.5
      material: gas
      rho: 0.1
      P: 0.1
    t_end: 0.2
    spacing: 0.01
    mass: 0.004
    window:
    - 0.0
    - 1.0
    blip_interface: 0.5
groups:
- name: test1 matched to test1-2d-100
  case: test1-100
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
- name: test2 matched to test2-2d-100
  case: test2-100
  axes:
    scheme: *id001
    layout: *id002
    alpha_p:
    - 0.0
    - 0.3
    - 1.0
