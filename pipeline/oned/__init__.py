"""The one-dimensional solver's Python layer.

The pure Numba kernels are in :mod:`pipeline.sph1d` (over the pair physics every dimension
shares, :mod:`pipeline.sph`); this package holds the particle set-up and the chunked time loop
(:mod:`.solver`), the cost answers (:mod:`.cost`), the scores of a run (:mod:`.metrics`), the
reference runs of cases without an exact solution (:mod:`.reference`) and the built-in 1D cases
as data (:mod:`.paper_cases`, :mod:`.standard_cases`, :mod:`.strength_cases`), and is chosen
through :mod:`pipeline.registry` for cases with ``dimension: 1`` (the default). Its sibling for
``dimension: 2`` is :mod:`pipeline.twod` over :mod:`pipeline.sph2d`.
"""
