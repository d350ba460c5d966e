"""Type stubs of the extension module ``space_arm_controller._native`` (Rust, PyO3)."""

import os
from typing import Any, Dict, Mapping, Optional, Sequence, SupportsFloat, Tuple, Union, final

import numpy as np
from numpy.typing import NDArray

from ._status import Status
from ._types import Diagnostics

__version__: str
#: The largest joint count of ``Ptppc(joints=...)``.
MAX_JOINTS: int
#: The wire contract's status bits by their contract names (from the Rust ``ipc_types::status``).
STATUS_BITS: Dict[str, int]
#: The paper's tracking-differentiator gains: p0, p1, p2, s1, s2.
PAPER_TD_GAINS: Dict[str, float]

#: Joint angles: a one-dimensional array (float64 is read without conversion) or a sequence.
_Angles = Union[NDArray[Any], Sequence[SupportsFloat]]
#: A per-joint parameter: one value per joint, or one number for every joint.
_PerJoint = Union[SupportsFloat, NDArray[Any], Sequence[SupportsFloat]]

class ControllerError(ValueError):
    """A configuration, first sample or argument the controller refuses (Rust's message)."""

@final
class Ptppc:
    """A control law of run-time joint count: the PTPPC, or the traditional PPC a scenario selects."""

    def __init__(
        self,
        *,
        joints: int = 6,
        delta: float,
        gamma: float,
        xi: float,
        settling_time_s: float,
        k: _PerJoint,
        torque_limit_nm: _PerJoint,
        funnel_q_initial: _PerJoint,
        funnel_q_steady: _PerJoint,
        funnel_x_initial: _PerJoint,
        funnel_x_steady: _PerJoint,
        reference_q_rad: _PerJoint,
        td_gains: Optional[Mapping[str, float]] = None,
        td_substeps: int = 1,
    ) -> None: ...
    @classmethod
    def from_scenario(cls, path: Union[str, "os.PathLike[str]"]) -> "Ptppc": ...
    @classmethod
    def from_toml(cls, text: str) -> "Ptppc": ...
    def start(self, t0: float, q0: _Angles) -> Tuple[NDArray[np.float64], Status]: ...
    def step(self, t: float, q: _Angles) -> Tuple[NDArray[np.float64], Status]: ...
    def step_into(self, t: float, q: _Angles, tau_out: NDArray[np.float64]) -> Status: ...
    def diagnostics(self) -> Diagnostics: ...
    def reset(self) -> None: ...
    @property
    def joints(self) -> int: ...
    @property
    def law_name(self) -> str: ...
    @property
    def steps(self) -> int: ...
    @property
    def rejections(self) -> int: ...
