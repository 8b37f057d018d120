# The 1D counterparts of the 2D studies (`make figures2d`), at the 2D studies' spacing: test1 at
# 1/200 (test1-2d-200), test2 and test3 at 1/100 (test2-2d-100, test3-2d-100), test3 at 1/50 (the
# axis of impact-2d-50); the same axes, with the 1D fixed step dt0 (1D has no cfl step yet). Equal mass: the first region's spacing is
# the 2D equal-mass lattice's sqrt(m_2D / rho), so m_1D = rho sqrt(m_2D / rho), and each layout
# has the same particle spacing along x in 1D and 2D (docs/equations.md, 2D cases). A case name
# with -2d inserted after its base (test1-200 -> test1-2d-200) is its 2D counterpart; test3-50
# is the impact's (pipeline/figures/answer2d.py).
name: match1d
description: The 1D counterparts of the 2D studies at their spacing (fixed dt0).
t_end: auto
cases:
  test1-200:
    description: test1 at spacing 0.005 (the 2D studies' x-spacing; equal-mass spacing
      of the first region sqrt(m_2D/rho) as in 2D)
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
    spacing: 0.005
    mass: 0.004
    window: null
    blip_interface: 0.8
    mach_material: middle
  test2-100:
    description: test2 at spacing 0.01 (the 2D studies' x-spacing; equal-mass spacing
      of the first region sqrt(m_2D/rho) as in 2D)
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
  test3-100:
    description: test3 at spacing 0.01 (the 2D studies' x-spacing; equal-mass spacing
      of the first region sqrt(m_2D/rho) as in 2D)
    units: cm-g-us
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
    - x0: 0.0
      x1: 0.6
      material: aluminium
      rho: 2.785
      v: 0.5328
      P: 0.0
    - x0: 0.6
      x1: 0.8
      material: aluminium
      rho: 2.785
      P: 0.0
    - x0: 0.8
      x1: 1.2
      material: light
      rho: 0.696
      P: 0.0
    - x0: 1.2
      x1: 1.4
      material: aluminium
      rho: 2.785
      P: 0.0
    t_end: 0.3
    spacing: 0.01
    mass: 0.013925000000000002
    window: null
    blip_interface: 0.8
  test3-50:
    description: test3 at spacing 0.02 (the 2D studies' x-spacing; equal-mass spacing
      of the first region sqrt(m_2D/rho) as in 2D)
    units: cm-g-us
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
    - x0: 0.0
      x1: 0.6
      material: aluminium
      rho: 2.785
      v: 0.5328
      P: 0.0
    - x0: 0.6
      x1: 0.8
      material: aluminium
      rho: 2.785
      P: 0.0
    - x0: 0.8
      x1: 1.2
      material: light
      rho: 0.696
      P: 0.0
    - x0: 1.2
      x1: 1.4
      material: aluminium
      rho: 2.785
      P: 0.0
    t_end: 0.3
    spacing: 0.02
    mass: 0.027850000000000003
    window: null
    blip_interface: 0.8
groups:
- name: test1 matched to test1-2d-200
  case: test1-200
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
    alpha_e:
    - 0.0
    - 0.5
    - 1.0
    - 2.0
    - 4.0
- name: test3 matched to test3-2d-100
  case: test3-100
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
- name: test3 matched to impact-2d-50
  case: test3-50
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
