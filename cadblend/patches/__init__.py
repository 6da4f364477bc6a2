"""Boolean-sum and boundary-interpolating patches: Coons (and, later, Gordon, low-rank, ...)."""

from .coons import coons, coons_evaluate, order_loop
from .coons_bicubic import coons_bicubic, coons_bicubic_evaluate
from .coons_blend import coons_blended
from .coons_g1 import G1Report, coons_g1, seam_angle
from .gordon import gordon

__all__ = ["coons", "coons_evaluate", "order_loop", "gordon"]
__all__ += ["coons_bicubic", "coons_bicubic_evaluate", "coons_blended", "coons_g1", "G1Report",
            "seam_angle"]
