"""The PTPPC/TD space-manipulator control law for Python.

The law is the Rust ``controller`` crate's, compiled into the extension module
``space_arm_controller._native``: a step computes bit for bit what ``controller replay`` computes
for the same scenario and samples.

>>> from space_arm_controller import Ptppc, Status
>>> law = Ptppc.from_scenario("scenarios/s1.toml")        # doctest: +SKIP
>>> tau, status = law.start(0.0, [0.0] * 6)                # doctest: +SKIP
>>> tau, status = law.step(0.001, [0.0] * 6)               # doctest: +SKIP

See :class:`Ptppc` and :class:`Status`, and the package README.
"""

from types import MappingProxyType
from typing import Mapping

from . import _native
from ._native import MAX_JOINTS, ControllerError, Ptppc
from ._status import Status
from ._types import Diagnostics

__version__: str = _native.__version__

#: The paper's tracking-differentiator gains (``td_gains=None`` in ``Ptppc(...)``), read-only.
PAPER_TD_GAINS: Mapping[str, float] = MappingProxyType(dict(_native.PAPER_TD_GAINS))

__all__ = [
    "MAX_JOINTS",
    "PAPER_TD_GAINS",
    "ControllerError",
    "Diagnostics",
    "Ptppc",
    "Status",
    "__version__",
]
