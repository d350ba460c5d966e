"""Types of the package's return values that are plain Python objects."""

from typing import TypedDict

import numpy as np
from numpy.typing import NDArray

__all__ = ["Diagnostics"]


class Diagnostics(TypedDict):
    """What ``Ptppc.diagnostics()`` returns: the last accepted step's signals."""

    #: t - t0, s.
    time_s: float
    #: Joint-angle error q~ per joint, rad.
    q_err_rad: NDArray[np.float64]
    #: Auxiliary state x per joint, rad/s.
    x: NDArray[np.float64]
    #: The tracking differentiator's velocity estimate per joint, rad/s.
    velocity_estimate_rad_s: NDArray[np.float64]
    #: q-funnel half-width per joint, rad (inf for the traditional PPC, which has no q funnel).
    alpha_q: NDArray[np.float64]
    #: x-funnel half-width per joint, rad/s.
    alpha_x: NDArray[np.float64]
