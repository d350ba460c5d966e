#!/usr/bin/env python3
"""Per-step cost of ``Ptppc.step`` and ``Ptppc.step_into`` from Python, in ns.

The law is S1's (``scenarios/s1.toml``), stepped along an S1-like trajectory: 1 kHz samples of
the joints approaching S1's set point, q = q_r (1 - e^(-t/3)), as in the Rust and C routes of
``cargo bench -p bench --bench embedding_routes``. Samples are prebuilt float64 arrays, so the timed
loop holds only the call and Python's own loop. Calls are timed in batches with
``time.perf_counter_ns``; p50 is the median of the batches' per-call times, mean the total time
over all calls. ``loop only`` times the same loop without the call (included in every number);
``step_into NaN`` feeds a NaN angle, which the law rejects before any arithmetic: what is left is
the binding's own cost (the call, argument checks, the copies and the status object).

    python controller/python/bench_step.py                # 200k calls, batches of 1000
    python controller/python/bench_step.py --json         # one JSON object, for scripts

Needs the package installed (``pip install ./controller/python``).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List

import numpy as np

import space_arm_controller as sac
from space_arm_controller import Ptppc, Status

REPO = Path(__file__).resolve().parents[2]
#: S1's set point, rad (scenarios/s1.toml gives it in degrees).
S1_TARGET = np.radians([30.0, 30.0, 30.0, 10.0, 30.0, 15.0])
PERIOD_S = 0.001


def trajectory(calls: int) -> List[np.ndarray]:
    """``calls + 1`` S1-like samples, q = q_r (1 - e^(-t/3)): the trajectory of the Rust, C and
    Python routes in ``cargo bench -p bench --bench embedding_routes``."""
    t = np.arange(calls + 1)[:, None] * PERIOD_S
    q = S1_TARGET * (1.0 - np.exp(-t / 3.0))
    return [np.ascontiguousarray(row) for row in q]


def timed_batches(run: Callable[[int, int], None], calls: int, batch: int) -> Dict[str, float]:
    """p50 (over batches) and mean (over calls) ns per call of ``run(first, last)`` on samples
    1 to ``calls``, in batches of ``batch`` calls."""
    per_call = []
    total_ns = 0
    for first in range(1, calls + 1, batch):
        last = min(first + batch, calls + 1)
        start = time.perf_counter_ns()
        run(first, last)
        elapsed = time.perf_counter_ns() - start
        total_ns += elapsed
        per_call.append(elapsed / (last - first))
    return {"p50_ns": statistics.median(per_call), "mean_ns": total_ns / calls}


def measure(scenario: Path, calls: int, batch: int) -> Dict[str, Dict[str, float]]:
    samples = trajectory(calls)
    times = [i * PERIOD_S for i in range(calls + 1)]
    out = np.empty(6)
    results: Dict[str, Dict[str, float]] = {}

    def fresh() -> Ptppc:
        law = Ptppc.from_scenario(scenario)
        law.start(times[0], samples[0])
        return law

    def loop_only(first: int, last: int) -> None:
        for i in range(first, last):
            times[i], samples[i]

    law = fresh()

    def step(first: int, last: int) -> None:
        for i in range(first, last):
            law.step(times[i], samples[i])

    law_into = fresh()

    def step_into(first: int, last: int) -> None:
        for i in range(first, last):
            law_into.step_into(times[i], samples[i], out)

    law_rejecting = fresh()
    nan = samples[0].copy()
    nan[0] = math.nan

    def step_into_nan(first: int, last: int) -> None:
        for i in range(first, last):
            law_rejecting.step_into(times[i], nan, out)

    # Warm up caches and the status cache on a throwaway law, then time each loop once.
    warm = fresh()
    for i in range(1, min(calls, 10_000) + 1):
        warm.step(times[i], samples[i])
        warm.step_into(times[i] + 0.5 * PERIOD_S, samples[i], out)
    results["step"] = timed_batches(step, calls, batch)
    results["step_into"] = timed_batches(step_into, calls, batch)
    results["step_into NaN"] = timed_batches(step_into_nan, calls, batch)
    results["loop only"] = timed_batches(loop_only, calls, batch)
    if law_rejecting.rejections != calls:
        sys.exit(f"the NaN samples were not all rejected: {law_rejecting!r}")
    # Numbers of rejected steps would be numbers of a different path: refuse to report them.
    for timed in (law, law_into):
        if timed.rejections or timed.steps != calls + 1:
            sys.exit(f"the trajectory was not accepted: {timed!r}")
    last_status = law.step(times[-1] + PERIOD_S, samples[-1])[1]
    assert not (last_status & Status.REJECTED_MASK)
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=200_000, help="timed calls per method (default 200000)")
    parser.add_argument("--batch", type=int, default=1_000, help="calls per perf_counter_ns batch (default 1000)")
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios" / "s1.toml")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    args = parser.parse_args()
    if args.calls < 1 or args.batch < 1:
        parser.error("--calls and --batch must be at least 1")
    results = measure(args.scenario, args.calls, args.batch)
    context = {
        "package": sac.__version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "calls": args.calls,
        "batch": args.batch,
        "scenario": str(args.scenario),
    }
    if args.json:
        print(json.dumps({**context, "results": results}))
        return
    print(
        f"space_arm_controller {context['package']} (Python {context['python']}, numpy {context['numpy']}): "
        f"{args.calls} calls per method in batches of {args.batch}, {args.scenario.name}"
    )
    for name, r in results.items():
        note = {
            "step_into NaN": "  (rejected before the law's arithmetic: the binding's own cost)",
            "loop only": "  (Python's loop and sample lookup, included above)",
        }.get(name, "")
        print(f"  {name:<13} p50 {r['p50_ns']:7.0f} ns/step   mean {r['mean_ns']:7.0f} ns/step{note}")


if __name__ == "__main__":
    main()
