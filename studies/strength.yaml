# Elastic-plastic strength in 1D (`make strength`): the four schemes against the mass-flux
# coefficient alpha_p and the viscosity alpha_v, over three resolutions, with the CFL time step,
# on the two cases scored by the exact elastic-plastic impact: ep-piston (ExactPack's piston
# problem as two plates closing) and flyer-cu (a copper flyer onto copper). Both are one
# material at one density, so equal-mass and equal-spacing are the same layout (no layout axis).
# Then test3's structure with strength, layered-plate (a copper flyer onto copper with an
# aluminium layer), over the schemes, both layouts, alpha_p and Monaghan's artificial stress,
# scored against its reference run (`pipeline reference layered-plate`, which `make strength`
# builds first): does the mass flux still remove the interface blip where the density jumps?
# Last, the piston in 2D (ep-piston-2d, plane strain, a periodic slab of 4,800 particles) over
# the schemes and alpha_p, scored against the same exact solution along x. Then the colliding
# rubber rings in 2D (rings-2d) over the schemes, with and without the artificial stress: do they
# bounce with it and fracture without it (the tensile instability)? And Gray, Monaghan and
# Swift's oscillating plate (plate-2d), scored on its period against thin-plate theory.
# The cases: pipeline/oned/strength_cases.py; the exact solution and the scores: docs/exact.md,
# docs/equations.md (strength, metrics). Format: docs/sweep.md.
name: strength
description: >-
  Schemes x alpha_p {0, 0.3, 1} x alpha_v {0.5, 1} x refine {1, 2, 4} with timestep cfl on the
  elastic-plastic impacts ep-piston and flyer-cu; schemes x layouts x alpha_p x artificial
  stress {0, 0.3} x refine {1, 2} on the layered plate; schemes x alpha_p on the piston in 2D;
  schemes x artificial stress {0, 0.3} on the colliding rubber rings in 2D; schemes x alpha_p
  {0, 0.3} on the oscillating plate in 2D.
fixed:
  timestep: cfl
groups:
  - name: one material, against the exact elastic-plastic impact
    case: [ep-piston, flyer-cu]
    t_end: auto
    axes:
      scheme: [m, n, v, traditional]
      alpha_p: [0.0, 0.3, 1.0]
      alpha_v: [0.5, 1.0]
      refine: [1, 2, 4]
  - name: the layered plate against its reference run
    case: layered-plate
    t_end: 1.0
    axes:
      scheme: [m, n, v, traditional]
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.3, 1.0]
      artificial_stress: [0.0, 0.3]
      refine: [1, 2]  # refine 4 in equal spacing is the reference's own resolution
  - name: the piston in 2D (plane strain), against the exact elastic-plastic impact
    case: ep-piston-2d
    t_end: auto
    axes:
      scheme: [m, n, v, traditional]
      alpha_p: [0.0, 0.3, 1.0]
  # The colliding rubber rings of Gray, Monaghan and Swift (2001) (rings-2d: two elastic annuli
  # at 0.059 c0 each, free surfaces, 1,960 particles): with Monaghan's artificial stress they
  # should bounce (rings_restitution > 0) and stay whole (rings_fragments 2); without it the
  # tensile instability should break them (rings_fragments_max > 2). Gray et al. have no mass
  # flux (alpha_p 0); the default alpha_p 0.3 is swept too: it damps the bounce and breaks the
  # rings with the artificial stress on (docs/equations.md, the colliding rings).
  - name: the colliding rubber rings, with and without the artificial stress
    case: rings-2d
    fixed:
      snapshots: 15  # rings_fragments_max looks at every snapshot: one each 25 us
    axes:
      scheme: [m, n, v, traditional]
      alpha_p: [0.0, 0.3]
      artificial_stress: [0.0, 0.3]
  # Gray, Monaghan and Swift's oscillating plate (plate-2d: 1,250 particles, the clamp held,
  # tip amplitude a quarter of the thickness), scored on its tip's period against thin-plate
  # theory (T = 0.2541). t_end 0.32 holds the crossings at T/2 and T of the SPH plate at
  # alpha_p 0, the first one only at alpha_p 0.3 (whose mass flux relaxes the bending strain:
  # twice the period); snapshots every 0.004 for the crossings. The m- and n-schemes are one
  # equation set here (one material, equal masses: the same period to 1e-13), so alpha_p 0.3
  # runs for m and traditional only. Measured: docs/equations.md, the oscillating plate.
  - name: plate-2d
    case: plate-2d
    t_end: 0.32
    fixed:
      snapshots: 81
    axes:
      scheme: [m, n, v, traditional]
      alpha_p: [0.0, 0.3]
    exclude:
      - {scheme: [n, v], alpha_p: 0.3}
  # The same plate at five times the amplitude (plate-2d-large, V_f 0.01: tip amplitude about
  # the thickness): the SPH plate softens with the amplitude; does the artificial stress
  # (against the tensile instability of the stretched surface) change that?
  - name: plate-2d-large
    case: plate-2d-large
    t_end: 0.32
    fixed:
      snapshots: 81
      alpha_p: 0.0
    axes:
      scheme: [m, traditional]
      artificial_stress: [0.0, 0.3]
