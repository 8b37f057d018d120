"""Speed benchmarks (``pipeline bench``): one module per part of the pipeline.

- :mod:`.solver`: ``bench_solver(repeats)``, ns per particle-step of each scheme;
- :mod:`.exact`: ``bench_exact(repeats)``, exact-solution time;
- :mod:`.sweep`: ``bench_sweep()``, sweep throughput on 1 and 2 workers.

Each ``bench_*`` function prints a table and returns a list of row dicts. Timings are medians
over repeats, single core, compilation excluded (a warm-up call first); they are noisy on a
shared machine.
"""
