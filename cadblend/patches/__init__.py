"""Boolean-sum and boundary-interpolating patches: Coons (and, later, Gordon, low-rank, ...)."""

from .coons import coons, coons_evaluate, order_loop

__all__ = ["coons", "coons_evaluate", "order_loop"]
