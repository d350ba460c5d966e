"""The status word of a control step, as an :class:`enum.IntFlag`.

The bits are the wire contract's (``ipc_types::status`` in the Rust workspace); the package's tests
check every value against the table the extension module exports from that crate.
"""

from __future__ import annotations

import enum
from typing import List

__all__ = ["Status"]

#: Joints with a clamp bit each (the status word has room for joints 1 to 8).
_CLAMP_JOINTS = 8


class Status(enum.IntFlag):
    """Bits of the status word ``start``/``step``/``step_into`` return.

    Clamp bits are per joint, **1-based** as in the paper and in every error message:
    ``CLAMP_Q_1`` is joint 1 (the contract's ``CLAMP_Q_JOINT0``, an alias here), ``CLAMP_Q_8`` joint
    8. ``Status.clamp_q(j)`` / ``Status.clamp_x(j)`` give the bit of joint ``j``;
    ``status.clamped_q_joints()`` / ``clamped_x_joints()`` list the joints a status flags.

    When ``status & Status.REJECTED_MASK`` (``status.is_rejected``), the torque is the safe
    output, zero on every joint, not a control-law result; see the package README.
    """

    # Joint j's normalised angle error left its open set and was held just inside it.
    CLAMP_Q_1 = 1 << 0
    CLAMP_Q_2 = 1 << 1
    CLAMP_Q_3 = 1 << 2
    CLAMP_Q_4 = 1 << 3
    CLAMP_Q_5 = 1 << 4
    CLAMP_Q_6 = 1 << 5
    CLAMP_Q_7 = 1 << 6
    CLAMP_Q_8 = 1 << 7
    # Joint j's normalised auxiliary state left its open set and was held just inside it.
    CLAMP_X_1 = 1 << 8
    CLAMP_X_2 = 1 << 9
    CLAMP_X_3 = 1 << 10
    CLAMP_X_4 = 1 << 11
    CLAMP_X_5 = 1 << 12
    CLAMP_X_6 = 1 << 13
    CLAMP_X_7 = 1 << 14
    CLAMP_X_8 = 1 << 15
    #: A non-finite time or joint angle: safe output, state not advanced.
    REJECTED_NON_FINITE = 1 << 16
    #: A time not later than the previous accepted one: safe output, state not advanced.
    REJECTED_OUT_OF_ORDER = 1 << 17
    #: At least one joint torque was limited to the configured torque limit.
    TORQUE_SATURATED = 1 << 18
    #: Not started (no valid first sample, or after ``reset``): safe output.
    NOT_STARTED = 1 << 19
    #: The tracking differentiator's sinh argument reached its overflow guard this step.
    TD_SATURATED = 1 << 20
    #: Set by the plant in its own records when no command arrived in time; never by a controller.
    DEADLINE_MISSED = 1 << 21

    # The contract's names (aliases: a status shows the per-joint names above).
    CLAMP_Q_JOINT0 = CLAMP_Q_1
    CLAMP_X_JOINT0 = CLAMP_X_1
    #: Every q-funnel clamp bit (joints 1 to 8).
    CLAMP_Q_MASK = 0xFF
    #: Every x-funnel clamp bit (joints 1 to 8).
    CLAMP_X_MASK = 0xFF << 8
    #: The bits meaning the torque is the safe output (zero), not a control-law result.
    REJECTED_MASK = REJECTED_NON_FINITE | REJECTED_OUT_OF_ORDER | NOT_STARTED

    @classmethod
    def clamp_q(cls, joint: int) -> Status:
        """The q-funnel clamp bit of ``joint`` (1 to 8)."""
        return cls(cls.CLAMP_Q_JOINT0 << _joint_index(joint))

    @classmethod
    def clamp_x(cls, joint: int) -> Status:
        """The x-funnel clamp bit of ``joint`` (1 to 8)."""
        return cls(cls.CLAMP_X_JOINT0 << _joint_index(joint))

    def clamped_q_joints(self) -> List[int]:
        """The joints (1-based) whose q-funnel clamp bit is set."""
        return [j for j in range(1, _CLAMP_JOINTS + 1) if self & Status.clamp_q(j)]

    def clamped_x_joints(self) -> List[int]:
        """The joints (1-based) whose x-funnel clamp bit is set."""
        return [j for j in range(1, _CLAMP_JOINTS + 1) if self & Status.clamp_x(j)]

    @property
    def is_rejected(self) -> bool:
        """True when the torque is the safe output (a bit of ``REJECTED_MASK`` is set)."""
        return bool(self & Status.REJECTED_MASK)


def _joint_index(joint: int) -> int:
    """The 0-based bit offset of a 1-based joint, refusing joints without a bit."""
    if isinstance(joint, bool) or not isinstance(joint, int) or not 1 <= joint <= _CLAMP_JOINTS:
        raise ValueError(f"joint must be an integer from 1 to {_CLAMP_JOINTS}; got {joint!r}")
    return joint - 1
