"""Tests of the installed ``space_arm_controller`` package.

The main test replays the joint angles of a real S1 run (the workspace's ``launch`` binary) through
``controller replay`` and through the package, and requires every torque and status to be
identical as f64 bit patterns. The others check refusals against the CLI's own messages, the
keyword constructor against a scenario file, the status bits against the Rust contract, and the
type stubs with mypy.

The binaries come from ``SPACE_ARM_BIN_DIR`` (default ``<repo>/target/release``); if ``launch`` or
``controller`` is missing there, they are built with cargo first.
"""

from __future__ import annotations

import ast
import math
import os
import subprocess
import sys
import textwrap
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterator, List, Tuple

import numpy as np
import pytest

import space_arm_controller as sac
from space_arm_controller import ControllerError, Ptppc, Status
from space_arm_controller import _native

REPO = Path(__file__).resolve().parents[3]
PACKAGE_DIR = Path(sac.__file__).resolve().parent
S1 = REPO / "scenarios" / "s1.toml"
S5 = REPO / "scenarios" / "s5.toml"
JOINTS = 6
Q_COLUMNS = [f"q{i}_rad" for i in range(1, JOINTS + 1)]
REPLAY_INPUT_HEADER = "t," + ",".join(f"q{i}" for i in range(1, JOINTS + 1))
REPLAY_OUTPUT_HEADER = "t," + ",".join(f"tau{i}" for i in range(1, JOINTS + 1)) + ",status"


# --------------------------------------------------------------------------------------------
# Binaries and the S1 run (once per session)


@pytest.fixture(scope="session")
def bin_dir() -> Path:
    """The folder with ``launch`` and ``controller``: ``SPACE_ARM_BIN_DIR``, or target/release built
    with cargo when either is missing there."""
    given = os.environ.get("SPACE_ARM_BIN_DIR")
    directory = Path(given) if given else REPO / "target" / "release"
    needed = [directory / "launch", directory / "controller"]
    if not given and not all(p.is_file() for p in needed):
        subprocess.run(
            ["cargo", "build", "--release", "-p", "bench", "-p", "plant", "-p", "controller"],
            cwd=REPO,
            check=True,
        )
    missing = [str(p) for p in needed if not p.is_file()]
    if missing:
        where = "SPACE_ARM_BIN_DIR" if given else "`cargo build --release`"
        pytest.fail(f"missing (from {where}): {missing}")
    return directory


def run_cli(bin_dir: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """Runs the ``controller`` command; never raises on a non-zero exit."""
    return subprocess.run([str(bin_dir / "controller"), *args], capture_output=True, text=True, timeout=300)


def replay_cli(bin_dir: Path, config: Path, input_csv: Path, output_csv: Path) -> None:
    result = run_cli(bin_dir, "replay", "--scenario", str(config), "--input", str(input_csv), "--output", str(output_csv))
    assert result.returncode == 0, result.stderr


def cli_error(bin_dir: Path, config: Path, input_csv: Path, output_csv: Path) -> str:
    """The message ``controller replay`` prints after ``error: `` (it fails, leaving no output)."""
    result = run_cli(bin_dir, "replay", "--scenario", str(config), "--input", str(input_csv), "--output", str(output_csv))
    assert result.returncode != 0, "the CLI accepted what was meant to be refused"
    assert result.stderr.startswith("error: "), result.stderr
    assert result.stderr.endswith("\n") and not output_csv.exists()
    # The CLI adds one newline to the message; a TOML parser's message may end with its own.
    return result.stderr[len("error: ") : -1]


@dataclass
class S1Run:
    """The recorded S1 joint angles as replay input, as text rows and as floats."""

    input_csv: Path
    rows: List[List[str]]  # t, q1..q6 as the telemetry printed them

    def samples(self) -> Iterator[Tuple[float, List[float]]]:
        for row in self.rows:
            yield float(row[0]), [float(c) for c in row[1:]]


@pytest.fixture(scope="module")
def s1_run(bin_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> S1Run:
    """Runs S1 in lockstep and converts its telemetry to a replay input, copying cells as text."""
    root = tmp_path_factory.mktemp("s1")
    out = root / "run"  # must not exist: the launcher refuses a non-empty folder
    result = subprocess.run(
        [str(bin_dir / "launch"), str(S1), "--lockstep", "--no-progress", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    lines = (out / "pair0" / "telemetry.csv").read_text().splitlines()
    header = lines[0].split(",")
    columns = [header.index("t_s")] + [header.index(c) for c in Q_COLUMNS]
    # Cells are copied as text, so no float is re-printed between the run and either replay.
    rows = [[cells[i] for i in columns] for cells in (line.split(",") for line in lines[1:])]
    input_csv = root / "q.csv"
    input_csv.write_text("\n".join([REPLAY_INPUT_HEADER] + [",".join(r) for r in rows]) + "\n")
    # A real run: 40 s at 1 kHz, and the arm moved (the set point is 10 to 30 degrees away).
    assert len(rows) >= 40_000
    assert max(abs(float(c)) for c in rows[-1][1:]) > 0.1
    return S1Run(input_csv=input_csv, rows=rows)


def read_replay_output(path: Path) -> Tuple[List[str], np.ndarray, List[int]]:
    """(t cells, torques as an (n, 6) float64 array, statuses) of a ``controller replay`` output.

    The CLI prints Rust's shortest round-trip form, so ``float`` recovers its exact f64.
    """
    lines = path.read_text().splitlines()
    assert lines[0] == REPLAY_OUTPUT_HEADER
    cells = [line.split(",") for line in lines[1:]]
    tau = np.array([[float(c) for c in row[1 : 1 + JOINTS]] for row in cells], dtype=np.float64)
    return [row[0] for row in cells], tau, [int(row[-1]) for row in cells]


def replay_python(law: Ptppc, run: S1Run, *, into: bool) -> Tuple[np.ndarray, List[int]]:
    """The S1 samples through the package: the first row to ``start``, the rest to ``step``."""
    samples = run.samples()
    t0, q0 = next(samples)
    tau = np.empty((len(run.rows), JOINTS), dtype=np.float64)
    first, status = law.start(t0, np.array(q0))
    tau[0] = first
    statuses = [int(status)]
    if into:
        out = np.empty(JOINTS, dtype=np.float64)
        for i, (t, q) in enumerate(samples, start=1):
            statuses.append(int(law.step_into(t, np.array(q), out)))
            tau[i] = out
    else:
        for i, (t, q) in enumerate(samples, start=1):
            step_tau, status = law.step(t, q)
            tau[i] = step_tau
            statuses.append(int(status))
    return tau, statuses


def assert_bit_identical(python: np.ndarray, cli: np.ndarray) -> None:
    """Equal as f64 bit patterns (so -0.0 differs from 0.0 and no tolerance hides a difference)."""
    assert python.shape == cli.shape
    differ = np.argwhere(python.view(np.uint64) != cli.view(np.uint64))
    shown = [(int(r), int(j) + 1, python[r, j].hex(), cli[r, j].hex()) for r, j in differ[:5]]
    assert differ.size == 0, f"{len(differ)} torques differ (row, joint, python, cli): {shown}"


@pytest.mark.parametrize(
    ("scenario", "law_name"),
    [(S1, "ptppc"), (S5, "traditional_ppc")],
    ids=["s1-ptppc", "s5-traditional-ppc-on-s1-angles"],
)
def test_replay_of_s1_is_bit_identical_to_the_cli(
    bin_dir: Path, s1_run: S1Run, tmp_path: Path, scenario: Path, law_name: str
) -> None:
    cli_csv = tmp_path / "tau.csv"
    replay_cli(bin_dir, scenario, s1_run.input_csv, cli_csv)
    t_cells, cli_tau, cli_status = read_replay_output(cli_csv)
    assert t_cells == [row[0] for row in s1_run.rows]
    assert np.count_nonzero(cli_tau) > cli_tau.size // 2, "a replay of zeros proves nothing"

    for into in (False, True):
        law = Ptppc.from_scenario(scenario)
        assert law.law_name == law_name
        tau, status = replay_python(law, s1_run, into=into)
        assert_bit_identical(tau, cli_tau)
        assert status == cli_status
        assert law.steps == len(s1_run.rows) and law.rejections == 0


# --------------------------------------------------------------------------------------------
# Status bits


def test_status_bits_are_the_contracts() -> None:
    # The native table is built from ipc_types::status, so a contract change cannot pass unseen.
    assert set(_native.STATUS_BITS) == {
        "CLAMP_Q_JOINT0",
        "CLAMP_X_JOINT0",
        "CLAMP_Q_MASK",
        "CLAMP_X_MASK",
        "REJECTED_NON_FINITE",
        "REJECTED_OUT_OF_ORDER",
        "TORQUE_SATURATED",
        "NOT_STARTED",
        "TD_SATURATED",
        "DEADLINE_MISSED",
        "REJECTED_MASK",
    }
    for name, value in _native.STATUS_BITS.items():
        assert Status[name] == value, name
    q0, x0 = _native.STATUS_BITS["CLAMP_Q_JOINT0"], _native.STATUS_BITS["CLAMP_X_JOINT0"]
    for joint in range(1, 9):
        assert Status[f"CLAMP_Q_{joint}"] == Status.clamp_q(joint) == q0 << (joint - 1)
        assert Status[f"CLAMP_X_{joint}"] == Status.clamp_x(joint) == x0 << (joint - 1)
    assert Status.CLAMP_Q_MASK == sum(Status.clamp_q(j) for j in range(1, 9))
    assert Status.CLAMP_X_MASK == sum(Status.clamp_x(j) for j in range(1, 9))
    status = Status.clamp_q(2) | Status.clamp_x(6) | Status.TORQUE_SATURATED
    assert status.clamped_q_joints() == [2] and status.clamped_x_joints() == [6]
    assert not status.is_rejected and Status.NOT_STARTED.is_rejected
    for bad in (0, 9, 1.0, True):
        with pytest.raises(ValueError):
            Status.clamp_q(bad)  # type: ignore[arg-type]


def test_package_exports() -> None:
    assert sac.__version__ == _native.__version__ and sac.__version__.count(".") == 2
    assert sac.MAX_JOINTS == 8
    assert dict(sac.PAPER_TD_GAINS) == {"p0": 18.0, "p1": 18.0, "p2": 18.0, "s1": 9.0, "s2": 9.0}
    assert issubclass(ControllerError, ValueError)
    assert set(sac.__all__) <= set(dir(sac))


# --------------------------------------------------------------------------------------------
# Bad input


def s1_law() -> Ptppc:
    law = Ptppc.from_scenario(S1)
    law.start(0.0, np.zeros(JOINTS))
    return law


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_angle_yields_zero_torque_and_leaves_the_state(bad: float) -> None:
    law, twin = s1_law(), s1_law()
    q = np.full(JOINTS, 0.01)
    law.step(0.001, q)
    twin.step(0.001, q)
    broken = q.copy()
    broken[3] = bad
    tau, status = law.step(0.002, broken)
    assert tau.dtype == np.float64 and tau.shape == (JOINTS,)
    assert tau.view(np.uint64).tolist() == [0] * JOINTS  # +0.0 exactly
    assert status == Status.REJECTED_NON_FINITE and status.is_rejected
    assert (law.steps, law.rejections) == (2, 1)
    out = np.full(JOINTS, 7.0)
    assert law.step_into(0.002, broken, out) == Status.REJECTED_NON_FINITE
    assert out.tolist() == [0.0] * JOINTS
    # Not advanced: the next good sample gives what the law that never saw it gives.
    after, _ = law.step(0.002, q)
    expected, _ = twin.step(0.002, q)
    assert after.view(np.uint64).tolist() == expected.view(np.uint64).tolist()
    _, status = law.step(math.nan, q)
    assert status == Status.REJECTED_NON_FINITE


def test_out_of_order_time_not_started_and_reset() -> None:
    law = Ptppc.from_scenario(S1)
    tau, status = law.step(0.0, np.zeros(JOINTS))
    assert status == Status.NOT_STARTED and not tau.any()
    law.start(0.0, np.zeros(JOINTS))
    law.step(0.001, np.zeros(JOINTS))
    tau, status = law.step(0.001, np.zeros(JOINTS))
    assert status == Status.REJECTED_OUT_OF_ORDER and not tau.any()
    assert (law.steps, law.rejections) == (2, 1)
    law.reset()
    assert law.step(0.002, np.zeros(JOINTS))[1] == Status.NOT_STARTED
    tau, status = law.start(0.0, np.zeros(JOINTS))
    assert status == 0 and np.all(tau > 0) and law.steps == 1


def test_resumes_after_a_one_and_a_half_second_gap() -> None:
    # The caller's loop stalled for 1.5 s. After a gap over 1 s the law re-synchronises on 3
    # consecutive in-order samples at most 1 s apart: the first 2 get the safe output, then it
    # steps again (before, every later sample was rejected as out of order until reset).
    law = s1_law()
    q = np.zeros(JOINTS)
    assert not law.step(0.001, q)[1].is_rejected
    for k in range(100):
        tau, status = law.step(1.5 + k * 0.001, q)
        if k < 2:
            assert status & Status.REJECTED_MASK == Status.REJECTED_OUT_OF_ORDER, (k, status)
            assert tau.view(np.uint64).tolist() == [0] * JOINTS, k  # the safe output, +0.0
        else:
            assert not status.is_rejected, (k, status)
            assert np.all(np.isfinite(tau)) and tau.any(), (k, tau)
    assert (law.steps, law.rejections) == (2 + 98, 2)


def bad_toml_cases() -> Dict[str, str]:
    s1 = S1.read_text()
    assert "delta = 0.9\n" in s1 and "xi = 0.6 " in s1
    return {
        "delta-out-of-range": s1.replace("delta = 0.9\n", "delta = 1.5\n"),
        "xi-below-theorem-1": s1.replace("xi = 0.6 ", "xi = 0.3 "),
        "misspelt-key": s1.replace("delta = 0.9\n", "detla = 0.9\n"),
        "unknown-table": s1 + "\n[contoller]\nk = 1.0\n",
        "not-toml": s1.replace("[controller]\n", "[controller\n"),
    }


@pytest.mark.parametrize("case", sorted(bad_toml_cases()))
def test_an_invalid_scenario_raises_the_cli_message(bin_dir: Path, tmp_path: Path, case: str) -> None:
    text = bad_toml_cases()[case]
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    q_csv = tmp_path / "q.csv"
    q_csv.write_text(REPLAY_INPUT_HEADER + "\n0,0,0,0,0,0,0\n")
    expected = cli_error(bin_dir, bad, q_csv, tmp_path / "out.csv")
    with pytest.raises(ControllerError) as from_text:
        Ptppc.from_toml(text)
    assert str(from_text.value) == expected
    with pytest.raises(ValueError) as from_file:
        Ptppc.from_scenario(bad)
    assert str(from_file.value) == expected


def test_an_unreadable_scenario_raises_the_cli_message(bin_dir: Path, tmp_path: Path) -> None:
    q_csv = tmp_path / "q.csv"
    q_csv.write_text(REPLAY_INPUT_HEADER + "\n0,0,0,0,0,0,0\n")
    for path in (tmp_path / "missing.toml", tmp_path):
        expected = cli_error(bin_dir, path, q_csv, tmp_path / "out.csv")
        with pytest.raises(ControllerError) as raised:
            Ptppc.from_scenario(path)
        assert str(raised.value) == expected


def test_a_first_sample_outside_the_funnel_raises_the_cli_message(bin_dir: Path, tmp_path: Path) -> None:
    # S1's set point is 30 degrees on joint 1 and funnel_q.initial is 1.32 rad: q1 = 2 rad is outside.
    q_csv = tmp_path / "q.csv"
    q_csv.write_text(REPLAY_INPUT_HEADER + "\n0,2,0,0,0,0,0\n")
    expected = cli_error(bin_dir, S1, q_csv, tmp_path / "out.csv")
    law = Ptppc.from_scenario(S1)
    with pytest.raises(ControllerError) as raised:
        law.start(0.0, [2.0, 0, 0, 0, 0, 0])
    assert expected == f"input line 2 cannot start the controller: {raised.value}"
    assert str(raised.value).startswith("joint 1: initial angle error")
    assert law.step(0.001, np.zeros(JOINTS))[1] == Status.NOT_STARTED


@pytest.mark.parametrize("length", [0, 5, 7, 9])
def test_wrong_length_angles_are_refused_naming_both_lengths(length: int) -> None:
    law = s1_law()
    for q in (np.zeros(length), [0.0] * length):
        with pytest.raises(ValueError, match=rf"^q has {length} values; this law has 6 joints$"):
            law.step(0.001, q)
        with pytest.raises(ValueError, match=rf"^q has {length} values; this law has 6 joints$"):
            law.step_into(0.001, q, np.zeros(JOINTS))
    with pytest.raises(ValueError, match=rf"^q0 has {length} values; this law has 6 joints$"):
        Ptppc.from_scenario(S1).start(0.0, [0.0] * length)
    assert (law.steps, law.rejections) == (1, 0), "a refused call must not step the law"


def first_step_bits(q: Any) -> List[int]:
    """The bit patterns of S1's first step after a start at rest, for the angles ``q``."""
    tau, _ = s1_law().step(0.001, q)
    return [int(bits) for bits in tau.view(np.uint64)]


def test_angles_of_other_types_and_shapes() -> None:
    q = [0.01, -0.02, 0.03, 0.0, 0.5, 1.0]
    expected = first_step_bits(np.array(q))
    strided = np.zeros(2 * JOINTS)
    strided[::2] = q
    unaligned = np.frombuffer(bytearray(8 * JOINTS + 1), dtype=np.float64, offset=1, count=JOINTS)
    unaligned[:] = q
    assert not unaligned.flags.aligned
    for as_given in (q, tuple(q), strided[::2], np.array(q)[::-1][::-1], unaligned):
        assert first_step_bits(as_given) == expected, type(as_given)
    # Other dtypes convert each value to f64 as Python's float() does.
    q32 = np.array(q, dtype=np.float32)
    assert first_step_bits(q32) == first_step_bits([float(v) for v in q32])
    q_int = np.array([0, 1, 0, 0, 1, 0], dtype=np.int64)
    assert first_step_bits(q_int) == first_step_bits([0.0, 1.0, 0.0, 0.0, 1.0, 0.0])
    law = s1_law()
    with pytest.raises(ValueError, match=r"^q must be one-dimensional; got an array of shape \(1, 6\)$"):
        law.step(0.002, np.zeros((1, JOINTS)))
    with pytest.raises(TypeError, match=r"^q\[2\]: "):
        law.step(0.002, [0.0, 0.0, "x", 0.0, 0.0, 0.0])  # type: ignore[list-item]
    assert law.steps == 1


REAL = r"a real number \(float or int\)"
REAL_ARRAY = r"must hold real numbers \(float or int\); got an array of dtype"


def test_complex_q_is_refused() -> None:
    # NumPy would convert each complex value to a float, dropping its imaginary part with only a
    # ComplexWarning: the warning filter makes such a conversion fail the test.
    law = s1_law()
    complex_q: Any = np.zeros(JOINTS, dtype=np.complex128)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(TypeError, match=rf"^q {REAL_ARRAY} complex128 and shape \(6,\)$"):
            law.step(0.001, complex_q)
        with pytest.raises(TypeError, match=rf"^q {REAL_ARRAY} complex128"):
            law.step_into(0.001, complex_q, np.zeros(JOINTS))
        with pytest.raises(TypeError, match=rf"^q0 {REAL_ARRAY} complex64"):
            Ptppc.from_scenario(S1).start(0.0, np.zeros(JOINTS, dtype=np.complex64))
        listed: Any = [0.0, 0.5 + 0j, 0.0, 0.0, 0.0, 0.0]
        with pytest.raises(TypeError, match=rf"^q\[1\] must be {REAL}, not complex$"):
            law.step(0.001, listed)
        listed[1] = np.complex64(0.5)
        with pytest.raises(TypeError, match=rf"^q\[1\] must be {REAL}, not numpy.complex64$"):
            law.step(0.001, listed)
        complex_t: Any = np.complex128(0.001)
        with pytest.raises(TypeError, match=rf"^t must be {REAL}, not numpy.complex128$"):
            law.step(complex_t, np.zeros(JOINTS))
        with pytest.raises(TypeError, match=rf"^k {REAL_ARRAY} complex128"):
            Ptppc(**{**s1_keywords(), "k": np.full(JOINTS, 3.0 + 0j)})
        with pytest.raises(TypeError, match=rf"^funnel_q_steady {REAL_ARRAY} complex128 and shape \(\)$"):
            Ptppc(**{**s1_keywords(), "funnel_q_steady": np.array(0.01 + 0j)})
        with pytest.raises(TypeError, match=rf"^delta must be {REAL}, not complex$"):
            Ptppc(**{**s1_keywords(), "delta": 0.9 + 0j})
    assert (law.steps, law.rejections) == (1, 0), "a refused call must not step the law"


def test_bool_joints_is_refused() -> None:
    # bool is an int subclass: joints=True was a 1-joint law.
    for bad in (True, False, np.bool_(True)):
        with pytest.raises(TypeError, match=r"^joints must be an int from 1 to 8, not bool$"):
            Ptppc(**{**s1_keywords(), "joints": bad})
    with pytest.raises(TypeError, match=r"^td_substeps must be an int from 1 to 1000, not bool$"):
        Ptppc(**{**s1_keywords(), "td_substeps": True})
    with pytest.raises(TypeError, match=r"^joints must be an int from 1 to 8: "):
        Ptppc(**{**s1_keywords(), "joints": 6.0})
    # Nor is a bool an angle or a time.
    law = s1_law()
    with pytest.raises(TypeError, match=rf"^q {REAL_ARRAY} bool"):
        law.step(0.001, np.ones(JOINTS, dtype=bool))
    flagged: Any = [True, 0.0, 0.0, 0.0, 0.0, 0.0]
    with pytest.raises(TypeError, match=rf"^q\[0\] must be {REAL}, not bool$"):
        law.step(0.001, flagged)
    with pytest.raises(TypeError, match=rf"^t must be {REAL}, not bool$"):
        law.step(True, np.zeros(JOINTS))
    assert law.steps == 1
    # Integers of NumPy still count, and ints where floats are meant.
    law = Ptppc(**{**s1_keywords(), "joints": np.int64(6), "td_substeps": np.int32(2), "settling_time_s": 20})
    assert law.joints == 6
    assert not law.start(0, [0, 0, 0, 0, 0, 0])[1].is_rejected


def test_step_into_writes_the_callers_array_only() -> None:
    law, twin = s1_law(), s1_law()
    q = np.full(JOINTS, 0.02)
    expected, expected_status = twin.step(0.001, q)
    longer = np.full(JOINTS + 2, -1.0)
    assert law.step_into(0.001, q, longer) == expected_status
    assert longer[:JOINTS].tolist() == expected.tolist() and longer[JOINTS:].tolist() == [-1.0, -1.0]
    strided = np.zeros(2 * JOINTS)[::2]  # not contiguous
    expected, _ = twin.step(0.002, q)
    law.step_into(0.002, q, strided)
    assert strided.tolist() == expected.tolist()
    unaligned = np.frombuffer(bytearray(8 * JOINTS + 1), dtype=np.float64, offset=1, count=JOINTS)
    assert not unaligned.flags.aligned and unaligned.flags.writeable
    expected, _ = twin.step(0.0025, q)
    law.step_into(0.0025, q, unaligned)
    assert unaligned.tolist() == expected.tolist()
    with pytest.raises(TypeError, match=r"float64; got an array of dtype float32 and shape \(6,\)"):
        law.step_into(0.003, q, np.zeros(JOINTS, dtype=np.float32))
    with pytest.raises(TypeError, match=r"float64; got a list"):
        law.step_into(0.003, q, [0.0] * JOINTS)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^tau_out has room for 5 values; this law has 6 joints$"):
        law.step_into(0.003, q, np.zeros(5))
    frozen = np.zeros(JOINTS)
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="not writeable"):
        law.step_into(0.003, q, frozen)
    assert frozen.tolist() == [0.0] * JOINTS
    assert law.steps == 4, "refused calls must not step the law"
    # q may be the output array itself (read before the output is borrowed).
    same = np.full(JOINTS, 0.02)
    expected, _ = twin.step(0.003, same)
    law.step_into(0.003, same, same)
    assert same.tolist() == expected.tolist()


def test_diagnostics() -> None:
    law = s1_law()
    law.step(0.25, np.full(JOINTS, 0.1))
    d = law.diagnostics()
    assert set(d) == {"time_s", "q_err_rad", "x", "velocity_estimate_rad_s", "alpha_q", "alpha_x"}
    assert d["time_s"] == 0.25
    for key in ("q_err_rad", "x", "velocity_estimate_rad_s", "alpha_q", "alpha_x"):
        assert d[key].dtype == np.float64 and d[key].shape == (JOINTS,), key
    # q~ = q - q_r with S1's set point (degrees in the file).
    q_r = [math.radians(v) for v in (30.0, 30.0, 30.0, 10.0, 30.0, 15.0)]
    assert d["q_err_rad"].tolist() == [0.1 - r for r in q_r]
    assert np.all(d["alpha_q"] < 1.32) and np.all(d["alpha_q"] > 0.01)
    traditional = Ptppc.from_scenario(S5)
    traditional.start(0.0, np.zeros(JOINTS))
    assert np.all(np.isinf(traditional.diagnostics()["alpha_q"]))


# --------------------------------------------------------------------------------------------
# The keyword constructor


def s1_keywords(joints: int = JOINTS) -> Dict[str, Any]:
    """S1's parameters as keywords (a 7th joint repeats the 6th)."""
    k = [3.0, 25.0, 6.0, 8.0, 25.0, 5.0, 5.0][:joints]
    q_r = [math.radians(v) for v in (30.0, 30.0, 30.0, 10.0, 30.0, 15.0, 15.0)][:joints]
    return dict(
        joints=joints,
        delta=0.9,
        gamma=0.8,
        xi=0.6,
        settling_time_s=20.0,
        k=k,
        torque_limit_nm=100.0,
        funnel_q_initial=1.32,
        funnel_q_steady=0.01,
        funnel_x_initial=np.full(joints, 1.72),
        funnel_x_steady=[0.1] * joints,
        reference_q_rad=np.array(q_r),
    )


def trajectory(joints: int, n: int = 2000) -> Iterator[Tuple[float, np.ndarray]]:
    """A smooth approach to S1's set point, 1 ms apart."""
    target = np.array([0.5236, 0.5236, 0.5236, 0.1745, 0.5236, 0.2618, 0.2618][:joints])
    for i in range(n):
        t = i * 0.001
        yield t, target * (1.0 - math.exp(-t / 0.3))


def test_keywords_give_the_scenario_files_law() -> None:
    from_file = Ptppc.from_scenario(S1)
    from_keywords = Ptppc(**s1_keywords(), td_gains=dict(sac.PAPER_TD_GAINS), td_substeps=1)
    assert from_keywords.law_name == "ptppc" and from_keywords.joints == JOINTS
    for i, (t, q) in enumerate(trajectory(JOINTS)):
        a = from_file.start(t, q) if i == 0 else from_file.step(t, q)
        b = from_keywords.start(t, q) if i == 0 else from_keywords.step(t, q)
        assert a[0].view(np.uint64).tolist() == b[0].view(np.uint64).tolist() and a[1] == b[1], i


def test_seven_joints_by_keywords() -> None:
    seven = Ptppc(**s1_keywords(7))
    six = Ptppc(**s1_keywords(6))
    assert seven.joints == 7 and repr(seven) == "Ptppc(law_name='ptppc', joints=7, steps=0, rejections=0)"
    for i, (t, q) in enumerate(trajectory(7)):
        tau7, status7 = seven.start(t, q) if i == 0 else seven.step(t, q)
        tau6, _ = six.start(t, q[:6]) if i == 0 else six.step(t, q[:6])
        assert tau7.shape == (7,) and np.all(np.isfinite(tau7))
        # Each joint's torque depends on that joint only: the first six match the 6-joint law.
        assert tau7[:6].view(np.uint64).tolist() == tau6.view(np.uint64).tolist(), i
        assert not status7.is_rejected
    out = np.empty(7)
    seven.step_into(2.0, np.zeros(7), out)
    assert np.all(np.isfinite(out)) and seven.diagnostics()["x"].shape == (7,)
    with pytest.raises(ValueError, match=r"^q has 6 values; this law has 7 joints$"):
        seven.step(2.1, np.zeros(6))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"k": [3.0] * 5}, "controller.k: has 5 values; expected one per joint (6)"),
        ({"k": np.ones(7)}, "controller.k: has 7 values; expected one per joint (6)"),
        ({"funnel_q_steady": [0.01] * 3}, "controller.funnel_q.steady: has 3 values; expected one per joint (6)"),
        ({"reference_q_rad": []}, "controller.reference.q_rad: has 0 values; expected one per joint (6)"),
        ({"k": [3.0, -1.0, 3.0, 3.0, 3.0, 3.0]}, "controller.k[2] = -1 is out of range: allowed "),
        ({"delta": 1.5}, "controller.delta = 1.5 is out of range: allowed 0 < value < 1"),
        ({"joints": 9}, "controller.joints = 9 is out of range: allowed an integer from 1 to 8"),
        ({"joints": 0}, "controller.joints = 0 is out of range: allowed an integer from 1 to 8"),
        ({"joints": -1}, "controller.joints = -1 is out of range: allowed an integer from 1 to 8"),
        ({"td_substeps": 0}, "controller.td.substeps = 0 is out of range: allowed an integer from 1 to 1000"),
        ({"td_substeps": -1}, "controller.td.substeps = -1 is out of range: allowed an integer from 1 to 1000"),
        ({"td_gains": {"p0": 18.0}}, "td_gains needs all of p0, p1, p2, s1, s2; p1 is missing"),
        ({"td_gains": {**sac.PAPER_TD_GAINS, "p3": 1.0}}, "td_gains has the key 'p3'; allowed: p0, p1, p2, s1, s2"),
        ({"td_gains": {**sac.PAPER_TD_GAINS, "s2": -9.0}}, "controller.td.s2[1] = -9 is out of range"),
        ({"k": np.ones((2, 3))}, "k must be one-dimensional; got an array of shape (2, 3)"),
    ],
)
def test_keyword_parameters_are_refused_with_the_rust_message(change: Dict[str, Any], message: str) -> None:
    keywords = {**s1_keywords(), **change}
    with pytest.raises(ValueError) as raised:
        Ptppc(**keywords)
    assert str(raised.value).startswith(message), str(raised.value)
    assert isinstance(raised.value, ControllerError)


def test_keyword_values_of_the_wrong_type_are_type_errors() -> None:
    with pytest.raises(TypeError, match=r"^k\[1\]: "):
        Ptppc(**{**s1_keywords(), "k": [3.0, "x", 3.0, 3.0, 3.0, 3.0]})
    with pytest.raises(TypeError, match="td_gains must be None"):
        Ptppc(**{**s1_keywords(), "td_gains": [18.0] * 5})
    with pytest.raises(TypeError):
        Ptppc(**{k: v for k, v in s1_keywords().items() if k != "xi"})  # a required keyword
    with pytest.raises(TypeError):
        Ptppc(6, 0.9)  # type: ignore[call-arg]  # keywords only


def test_a_scalar_is_broadcast_to_every_joint() -> None:
    scalar = Ptppc(**{**s1_keywords(), "k": 5.0, "reference_q_rad": np.float64(0.3)})
    listed = Ptppc(**{**s1_keywords(), "k": [5.0] * 6, "reference_q_rad": np.full(6, 0.3)})
    for i, (t, q) in enumerate(trajectory(JOINTS, 50)):
        a = scalar.start(t, q) if i == 0 else scalar.step(t, q)
        b = listed.start(t, q) if i == 0 else listed.step(t, q)
        assert a[0].tolist() == b[0].tolist()


def test_the_readme_example_runs() -> None:
    readme = (REPO / "controller" / "python" / "README.md").read_text()
    example = readme.split("```python\n", 1)[1].split("```", 1)[0]
    result = subprocess.run([sys.executable, "-c", example], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("1001 0 ["), result.stdout  # 1000 steps after start, status 0


# --------------------------------------------------------------------------------------------
# Type stubs


TYPED_USAGE = """
    from typing import List, Tuple
    import numpy as np
    from numpy.typing import NDArray
    from space_arm_controller import ControllerError, Diagnostics, Ptppc, Status

    law: Ptppc = Ptppc.from_scenario("s1.toml")
    other: Ptppc = Ptppc(delta=0.9, gamma=0.8, xi=0.6, settling_time_s=20.0, k=[3.0] * 7,
                         torque_limit_nm=100.0, funnel_q_initial=1.32, funnel_q_steady=0.01,
                         funnel_x_initial=np.full(7, 1.72), funnel_x_steady=0.1,
                         reference_q_rad=[0.5] * 7, joints=7, td_gains={"p0": 18.0}, td_substeps=2)
    first: Tuple[NDArray[np.float64], Status] = law.start(0.0, np.zeros(6))
    tau, status = law.step(0.001, [0.0] * 6)
    out: NDArray[np.float64] = np.empty(6)
    bits: Status = law.step_into(0.002, tau, out)
    rejected: bool = bits.is_rejected or bool(status & Status.REJECTED_MASK)
    joints: List[int] = status.clamped_q_joints()
    d: Diagnostics = law.diagnostics()
    t: float = d["time_s"]
    n: int = law.joints + law.steps + law.rejections
    name: str = law.law_name
    law.reset()
    try:
        Ptppc.from_toml("")
    except ControllerError as e:
        message: str = str(e)
"""

# Each line must be refused by mypy with this error code: proof that the stubs are read, not Any.
MISTYPED_USAGE = {
    "law.step(0.0)": "call-arg",
    "tau_as_str: str = law.step(0.0, [0.0])[0]": "assignment",
    "law.advance(0.0)": "attr-defined",
    "Ptppc(6)": "call-arg",
    "s: str = law.step_into(0.0, [0.0], np.zeros(6))": "assignment",
    "d = law.diagnostics()['tau']": "typeddict-item",
    "Ptppc.from_scenario(42)": "arg-type",
}


def run_mypy(tmp_path: Path, name: str, source: str) -> subprocess.CompletedProcess[str]:
    snippet = tmp_path / f"{name}.py"
    snippet.write_text(textwrap.dedent(source))
    cache = str(tmp_path / ".mypy")
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--cache-dir", cache, str(snippet)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=600,
    )


def test_the_stubs_parse_and_cover_the_native_module() -> None:
    stub = PACKAGE_DIR / "_native.pyi"
    assert (PACKAGE_DIR / "py.typed").is_file()
    tree = ast.parse(stub.read_text())
    declared = {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
    declared |= {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    public = {name for name in dir(_native) if not name.startswith("_") or name == "__version__"}
    assert public == declared
    ptppc = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Ptppc")
    methods = {n.name for n in ptppc.body if isinstance(n, ast.FunctionDef)}
    assert {m for m in dir(Ptppc) if not m.startswith("_")} == methods - {"__init__"}


def test_mypy_strict_accepts_typed_usage_and_refuses_mistakes(tmp_path: Path) -> None:
    pytest.importorskip("mypy", reason="mypy is not installed (pip install mypy)")
    good = run_mypy(tmp_path, "typed_usage", TYPED_USAGE)
    assert good.returncode == 0, good.stdout + good.stderr
    header = "import numpy as np\nfrom space_arm_controller import Ptppc\nlaw = Ptppc.from_toml('')\n"
    for i, (line, code) in enumerate(MISTYPED_USAGE.items()):
        bad = run_mypy(tmp_path, f"mistyped_{i}", header + line + "\n")
        assert bad.returncode == 1 and f"[{code}]" in bad.stdout, f"{line}: {bad.stdout}{bad.stderr}"
