"""Exact solutions of every case: a two-material Riemann solver for any EOS of the project and
wave-interaction tracking for layered data with free ends (docs/exact.md, docs/equations.md).

- :mod:`.material`: one material's EOS and :class:`UniformState`;
- :mod:`.riemann`: the two-material Riemann problem (solve once, sample many);
- :mod:`.tracking`: the fronts and zones of a layered case through time, event by event;
- :mod:`.solution`: the solution at one time (:class:`ExactSolution`) and the Exact dataset.

Public API (the aggregation, sweep and figures code against exactly this):

- :func:`solve_case` ``(case, t) -> ExactSolution`` (cached per case definition and ``t``)
- :class:`ExactSolution`: ``.t``, ``.case``, ``.sample(x)``, ``.domain``,
  ``.interface_position(x0)``, ``.waves``, ``.events``, ``.to_dataset(points=5601)``
- :func:`valid_until` ``(case) -> float`` (``math.inf`` if no interaction without a closed form)
- :class:`ExactError` (a :class:`pipeline.config.ConfigError`: one-line message)
- :func:`riemann` ``(left_state, right_state, left_material, right_material) -> RiemannSolution``
"""

from .material import ExactError, MaterialEOS, UniformState
from .riemann import RiemannSolution, Wave, riemann, solve_states
from .solution import ExactSolution, clear_caches, solve_case
from .tracking import Tracker, events, limit, valid_until

__all__ = [
    "limit",
    "ExactError",
    "ExactSolution",
    "MaterialEOS",
    "RiemannSolution",
    "UniformState",
    "Tracker",
    "Wave",
    "clear_caches",
    "events",
    "riemann",
    "solve_case",
    "solve_states",
    "valid_until",
]
