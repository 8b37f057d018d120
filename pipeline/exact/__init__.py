"""Exact solutions (placeholder while being written)."""
from .material import ExactError, State
from .riemann import RiemannSolution, riemann
