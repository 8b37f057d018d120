"""The Numba physics every dimension shares (imports only numpy, numba and math): what a pair
of particles does, written once for 1, 2 and 3 dimensions, with the dimension a compile-time
constant where it enters (docs/architecture.md; the model is SWIFT's ``dimension.h`` and
``hydro_iact.h``).

Modules: :mod:`.dimension` (``h = eta (m/rho)^(1/d)``, Omega from its sum, the traditional
``dh/dt``), :mod:`.schemes` (the four schemes as weights and force coefficients, with the scheme
as an integer code), :mod:`.dissipation` (mass flux, viscosity, heating, conduction, the signal
velocity), :mod:`.eos` (every EOS, also called by the exact solver), :mod:`.failures` (one code
per failure kind), :mod:`.timestep` (a particle's cfl step), :mod:`.strength` (elastic-plastic
deviatoric stress and its radial return; only the 1D loops call it today).

The loops over particles and pairs, the kernels, the neighbour searches and the geometry are
each dimension's: :mod:`pipeline.sph1d` and :mod:`pipeline.sph2d`. Notation: :mod:`pipeline.sph1d`.
"""
