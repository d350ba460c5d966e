#!/usr/bin/env python3
"""Checks a run folder's run.mcap against the CSV files beside it, with the `mcap` package (an MCAP
reader independent of the Rust writer).

    check_mcap.py RUN_DIR [--partial]

Checks: the summary section exists with statistics; every channel has a schema of encoding
jsonschema that parses and that Foxglove's JSON-schema reader accepts (one "type" string per
property); the metadata records run, scenario and realtime; every *.hgrm of the folder is attached
as it is; the message counts are the CSV row counts; every value of every message equals the CSV's
(floats compared as floats, non-finite ones as null; latencies as bench::summary::latency_samples
computes them); log_time = publish_time as the run metadata's time_base says; messages in
log-time order in the file.

--partial: a run whose processes did not all finish (killed): controller.csv may be missing and the
histograms absent. Prints one line; exits 1 with the first mismatch.
"""

import csv
import json
import math
import sys
from pathlib import Path

from mcap.reader import make_reader

TOPICS = ["/plant/state", "/plant/applied", "/timing", "/controller/step"]
JOINTS = 6
FOXGLOVE_TYPES = {"boolean", "string", "number", "integer", "object", "array"}


class Mismatch(Exception):
    pass


def fail(message):
    raise Mismatch(message)


def read_csv(path, required):
    """(header, rows as lists of str) of the complete lines of `path`; None if it is missing."""
    if not path.exists():
        if required:
            fail(f"{path.name} is missing")
        return None
    text = path.read_text()
    lines = text.split("\n")
    # A record file ends at a row boundary: the text after the last newline is not a row.
    lines = lines[:-1]
    if not lines:
        fail(f"{path.name} has no header")
    rows = list(csv.reader(lines))
    header, rows = rows[0], rows[1:]
    for i, row in enumerate(rows):
        if len(row) != len(header):
            fail(f"{path.name} line {i + 2}: {len(row)} cells, header has {len(header)}")
    return header, rows


def check_schema(schema, at):
    """Foxglove's parseJsonSchema: an object with properties, each of one type string."""
    kind = schema.get("type")
    if not isinstance(kind, str) or kind not in FOXGLOVE_TYPES:
        fail(f"schema {at}: type {kind!r} is not one of {sorted(FOXGLOVE_TYPES)}")
    if kind == "object":
        properties = schema.get("properties")
        if not isinstance(properties, dict) or not properties:
            fail(f"schema {at}: an object without properties")
        for name, sub in properties.items():
            check_schema(sub, f"{at}.{name}")
    if kind == "array":
        items = schema.get("items")
        if not isinstance(items, dict):
            fail(f"schema {at}: an array without items")
        check_schema(items, f"{at}[]")


def same_float(got, cell, at):
    expected = float(cell)
    if not math.isfinite(expected):
        if got is not None:
            fail(f"{at}: CSV {cell!r} (non-finite) but message has {got!r}, not null")
        return
    if isinstance(got, bool) or not isinstance(got, (int, float)):
        fail(f"{at}: CSV {cell!r} but message has {got!r}")
    if float(got) != expected or math.copysign(1.0, float(got)) != math.copysign(1.0, expected):
        fail(f"{at}: CSV {cell!r} = {expected!r} but message has {got!r}")


def same_int(got, expected, at):
    if isinstance(got, bool) or got != expected or (got is not None and not isinstance(got, int)):
        fail(f"{at}: expected {expected!r}, message has {got!r}")


def same_keys(message, keys, at):
    if set(message) != set(keys):
        fail(f"{at}: fields {sorted(message)} are not {sorted(keys)}")


def expect_state(msg, cell, at):
    same_keys(msg, ["t", "base_position", "base_orientation", "base_linear_velocity",
                    "base_angular_velocity", "q", "qd"], at)
    same_float(msg["t"], cell("t_s"), f"{at}.t")
    groups = [("base_position", "xyz", "base_p{}_m"), ("base_orientation", "wxyz", "base_q{}"),
              ("base_linear_velocity", "xyz", "base_v{}_mps"), ("base_angular_velocity", "xyz", "base_w{}_radps")]
    for field, axes, column in groups:
        same_keys(msg[field], list(axes), f"{at}.{field}")
        for a in axes:
            same_float(msg[field][a], cell(column.format(a)), f"{at}.{field}.{a}")
    for field, column in [("q", "q{}_rad"), ("qd", "qd{}_radps")]:
        if len(msg[field]) != JOINTS:
            fail(f"{at}.{field}: {len(msg[field])} values")
        for i in range(JOINTS):
            same_float(msg[field][i], cell(column.format(i + 1)), f"{at}.{field}[{i}]")


def expect_applied(msg, cell, at):
    same_keys(msg, ["t", "joint_torque", "base_torque"], at)
    same_float(msg["t"], cell("t_s"), f"{at}.t")
    if len(msg["joint_torque"]) != JOINTS or len(msg["base_torque"]) != 3:
        fail(f"{at}: torque arrays of {len(msg['joint_torque'])} and {len(msg['base_torque'])}")
    for i in range(JOINTS):
        same_float(msg["joint_torque"][i], cell(f"tau{i + 1}_nm"), f"{at}.joint_torque[{i}]")
    for i, a in enumerate("xyz"):
        same_float(msg["base_torque"][i], cell(f"base_tau_{a}_nm"), f"{at}.base_torque[{i}]")


def expect_step(msg, cell, at):
    groups = ["q_err", "x", "omega", "alpha_q", "alpha_x", "tau"]
    same_keys(msg, ["cycle", "t", "status"] + groups, at)
    same_int(msg["cycle"], int(cell("cycle")), f"{at}.cycle")
    same_float(msg["t"], cell("t_s"), f"{at}.t")
    same_int(msg["status"], int(cell("status")), f"{at}.status")
    for g in groups:
        if len(msg[g]) != JOINTS:
            fail(f"{at}.{g}: {len(msg[g])} values")
        for i in range(JOINTS):
            same_float(msg[g][i], cell(f"{g}_{i + 1}"), f"{at}.{g}[{i}]")


def expected_timing(cell):
    """One row as bench::summary::latency_samples takes it."""
    n = {name: int(cell(name)) for name in ["cycle", "scheduled_ns", "wake_ns", "publish_ns",
                                            "controller_receive_ns", "controller_send_ns",
                                            "torque_receive_ns", "status", "missed", "rejected", "stalled"]}
    diff = lambda a, b: max(n[a] - n[b], 0)
    answered = n["missed"] == 0 and n["rejected"] == 0
    answer = lambda v: v if answered else None
    return {
        "cycle": n["cycle"],
        "round_trip_ns": answer(diff("torque_receive_ns", "publish_ns")),
        "compute_ns": answer(diff("controller_send_ns", "controller_receive_ns")),
        "sensor_one_way_ns": answer(diff("controller_receive_ns", "publish_ns")),
        "torque_one_way_ns": answer(diff("torque_receive_ns", "controller_send_ns")),
        "wake_lateness_ns": diff("wake_ns", "scheduled_ns") if n["scheduled_ns"] > 0 else None,
        "missed": n["missed"] != 0,
        "rejected": n["rejected"] != 0,
        "stalled": n["stalled"] != 0,
        "status": n["status"],
    }


def expect_timing(msg, cell, at):
    expected = expected_timing(cell)
    same_keys(msg, list(expected), at)
    for key, value in expected.items():
        got = msg[key]
        if isinstance(value, bool):
            if got is not value:
                fail(f"{at}.{key}: expected {value}, message has {got!r}")
        else:
            same_int(got, value, f"{at}.{key}")


def check(run_dir, partial):
    path = run_dir / "run.mcap"
    if not path.exists():
        fail(f"{path} does not exist")
    csvs = {
        "/plant/state": read_csv(run_dir / "telemetry.csv", True),
        "/timing": read_csv(run_dir / "timing.csv", True),
        "/controller/step": read_csv(run_dir / "controller.csv", not partial),
    }
    csvs["/plant/applied"] = csvs["/plant/state"]
    expect = {"/plant/state": expect_state, "/plant/applied": expect_applied,
              "/controller/step": expect_step, "/timing": expect_timing}
    rows = {t: (csvs[t][1] if csvs[t] else []) for t in TOPICS}
    columns = {t: ({n: i for i, n in enumerate(csvs[t][0])} if csvs[t] else {}) for t in TOPICS}

    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        if summary is None:
            fail("no summary section")
        if summary.statistics is None:
            fail("the summary section has no statistics")
        if not summary.chunk_indexes:
            fail("no chunk indexes: the file is not chunked")
        stats = summary.statistics

        # Channels and schemas.
        by_topic = {}
        for channel in summary.channels.values():
            if channel.topic in by_topic:
                fail(f"two channels of topic {channel.topic}")
            by_topic[channel.topic] = channel
            schema = summary.schemas.get(channel.schema_id)
            if schema is None:
                fail(f"channel {channel.topic} has no schema")
            if schema.encoding != "jsonschema":
                fail(f"channel {channel.topic}: schema encoding {schema.encoding!r}, not jsonschema")
            if channel.message_encoding != "json":
                fail(f"channel {channel.topic}: message encoding {channel.message_encoding!r}, not json")
            try:
                document = json.loads(schema.data)
            except ValueError as e:
                fail(f"channel {channel.topic}: schema does not parse as JSON: {e}")
            if document.get("type") != "object":
                fail(f"channel {channel.topic}: schema root is not an object")
            check_schema(document, channel.topic)
        if sorted(by_topic) != sorted(TOPICS):
            fail(f"topics {sorted(by_topic)} are not {sorted(TOPICS)}")

        # Counts.
        for topic in TOPICS:
            count = stats.channel_message_counts.get(by_topic[topic].id, 0)
            if count != len(rows[topic]):
                fail(f"{topic}: {count} messages in the statistics, the CSV has {len(rows[topic])} rows")
        if stats.message_count != sum(len(r) for r in rows.values()):
            fail(f"statistics: {stats.message_count} messages in all")

        # Metadata.
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        for name in ["run", "scenario", "realtime"]:
            if name not in metadata:
                fail(f"no metadata record {name!r} (have {sorted(metadata)})")
        run = metadata["run"]
        for key in ["pair", "mode", "law", "time_base", "period_ns", "cycles", "cycles_planned",
                    "bench_version", "mcap_crate_version", "contract_version"]:
            if not run.get(key):
                fail(f"metadata run has no {key!r}: {run}")
        for key in ["plant", "controller"]:
            if not metadata["realtime"].get(key):
                fail(f"metadata realtime has no {key!r}")
        scenario = metadata["scenario"]
        if not scenario.get("toml"):
            fail("metadata scenario has no toml text")
        scenario_path = Path(scenario.get("path", ""))
        if scenario_path.is_file() and scenario_path.read_text() != scenario["toml"]:
            fail(f"metadata scenario toml differs from {scenario_path}")
        for topic in TOPICS:
            if run.get(f"messages {topic}") != str(len(rows[topic])):
                fail(f"metadata run: messages {topic} = {run.get(f'messages {topic}')!r}")

        # Attachments.
        attached = {a.name: a for a in reader.iter_attachments()}
        hgrm = sorted(p for p in run_dir.glob("*.hgrm"))
        if not hgrm and not partial:
            fail("the run folder has no *.hgrm histograms")
        if sorted(attached) != [p.name for p in hgrm]:
            fail(f"attachments {sorted(attached)} are not the folder's {[p.name for p in hgrm]}")
        for p in hgrm:
            a = attached[p.name]
            if a.data != p.read_bytes() or a.media_type != "text/plain":
                fail(f"attachment {p.name} differs from the file (or is not text/plain)")

        # Log times: the run's time base.
        time_base = run["time_base"]
        period_ns = int(run["period_ns"])
        wake = {}
        if csvs["/timing"]:
            header = csvs["/timing"][0]
            ci, wi = header.index("cycle"), header.index("wake_ns")
            wake = {int(r[ci]): int(r[wi]) for r in csvs["/timing"][1]}
        if time_base not in ("simulated", "clock_monotonic"):
            fail(f"metadata run: unknown time_base {time_base!r}")
        if (time_base == "simulated") != (run["mode"] == "lockstep"):
            fail(f"metadata run: time_base {time_base} in mode {run['mode']}")
        extrapolated = set()

        # Every message, in file order.
        index = {t: 0 for t in TOPICS}
        last_time = -1
        for _, channel, message in reader.iter_messages(log_time_order=False):
            topic = channel.topic
            i = index[topic]
            index[topic] += 1
            at = f"{topic} message {i}"
            if i >= len(rows[topic]):
                fail(f"{at}: more messages than CSV rows")
            row, col = rows[topic][i], columns[topic]
            cell = lambda name: row[col[name]]
            try:
                msg = json.loads(message.data)
            except ValueError as e:
                fail(f"{at}: not JSON: {e}")
            expect[topic](msg, cell, at)
            if message.log_time < last_time:
                fail(f"{at}: log time {message.log_time} before the previous message's {last_time}")
            last_time = message.log_time
            if message.publish_time != message.log_time:
                fail(f"{at}: publish_time {message.publish_time} != log_time {message.log_time}")
            cycle = i if topic.startswith("/plant/") else int(cell("cycle"))
            if time_base == "simulated":
                want = cycle * period_ns
            elif cycle in wake:
                want = wake[cycle]
            else:
                extrapolated.add(cycle)
                want = None
            if want is not None and message.log_time != want:
                fail(f"{at}: log time {message.log_time}, expected {want} (cycle {cycle}, {time_base})")
        for topic in TOPICS:
            if index[topic] != len(rows[topic]):
                fail(f"{topic}: {index[topic]} messages read, the CSV has {len(rows[topic])} rows")
        if str(len(extrapolated)) != run.get("log_time_extrapolated_cycles"):
            fail(f"{len(extrapolated)} cycles without a wake-up, metadata says {run.get('log_time_extrapolated_cycles')!r}")

    counts = ", ".join(f"{t} {len(rows[t])}" for t in TOPICS)
    print(f"check_mcap: OK {path}: {counts} messages equal the CSV rows; time base {time_base}; "
          f"metadata {', '.join(sorted(metadata))}; {len(attached)} attachment(s)")


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    flags = [a for a in argv[1:] if a.startswith("--")]
    if len(args) != 1 or any(f != "--partial" for f in flags):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        check(Path(args[0]), "--partial" in flags)
    except Mismatch as e:
        print(f"check_mcap: FAIL {args[0]}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
