# The standard 1D problems (`make standard`): every scheme and layout against the mass-flux
# coefficient alpha_p and the mass flux itself (the limited flux, the default, against the
# paper's unlimited one; alpha_p 0 has no flux, so it is run once, as `paper`, the run of the
# study before the option existed), with the CFL time step, on Toro's tests 1, 2, 3 and 5 (sod, vacuum,
# blast, colliding), the water-air shock tube, planar Noh, Woodward-Colella's interacting blast
# waves (scored against its reference run: `pipeline reference wc-blast`, which `make standard`
# builds first) and the two impacts (Mie-Gruneisen copper onto aluminium, Tillotson aluminium).
# The cases and their sources: pipeline/oned/standard_cases.py, docs/exact.md. Format: docs/sweep.md.
name: standard
description: >-
  Schemes x layouts x alpha_p {0, 0.3, 1} x mass flux {limited, paper} with timestep cfl on
  the standard problems.
fixed:
  timestep: cfl
groups:
  - name: problems with an exact solution
    case: [sod, vacuum, blast, colliding, water-air, noh-1d, cu-al-impact, al-impact-tillotson]
    t_end: auto
    axes:
      scheme: [m, n, v, traditional]
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.3, 1.0]
      mass_flux: [limited, paper]
    exclude:
      - {alpha_p: 0.0, mass_flux: limited}
  - name: Woodward-Colella against its reference run
    case: wc-blast
    t_end: 0.038
    axes:
      scheme: [m, n, v, traditional]
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.3, 1.0]
      mass_flux: [limited, paper]
    exclude:
      - {alpha_p: 0.0, mass_flux: limited}
