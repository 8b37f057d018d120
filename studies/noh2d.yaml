# Noh's implosion in 2D (`make sweep2d`): every scheme, alpha_p {0, 0.3}, alpha_e {0, 1}, refine 1
# and 2, timestep cfl, equal-spacing (Noh's mass rho Delta^2 makes the two lattices the same).
# Scored on r <= 0.35 against the closed form; wall heating: noh_central_density, the lowest density
# within r < t/6 (exact 16).
#
# Resolution: noh-2d at spacing 1/20 (refine 1) and 1/40 (refine 2); the built-in's 1/100 is refine 5
# of this case (docs/sweep.md).
name: noh2d
description: Schemes x alpha_p x alpha_e x refine on Noh's 2D implosion, timestep cfl.
t_end: auto
fixed:
  mass_flux: paper           # the paper's unlimited mass flux (docs/equations.md, the mass-flux limiter)
  timestep: cfl
  layout: equal-spacing
cases:
  noh-2d-20:
    dimension: 2
    description: 'noh-2d at 5x its spacing: Noh''s implosion: ideal gas 5/3 on the disc r <= 1 moving
      inwards at speed 1'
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
    spacing: 0.05
    mass: 0.0025
    boundaries:
      left: free
      right: free
      bottom: free
      top: free
    window:
      kind: noh
      r_max: 0.35
groups:
- case: noh-2d-20
  axes:
    scheme:
    - m
    - n
    - v
    - traditional
    alpha_p:
    - 0.0
    - 0.3
    alpha_e:
    - 0.0
    - 1.0
    refine:
    - 1
    - 2
