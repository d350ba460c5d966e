#!/usr/bin/env python3
"""Checks a run folder's run.mcap against the CSV files beside it, with readers independent of the
Rust writer: the `mcap` package for the file, Google's `protobuf` package for the messages (each
decoded with the FileDescriptorSet its channel's schema carries).

    check_mcap.py RUN_DIR [--partial] [--unfinished] [--tool-fk FILE] [--series FILE]

Checks: the summary section exists with statistics; every channel's schema is a protobuf
FileDescriptorSet that Google's descriptor pool accepts, naming the channel's message type; every
message decodes with it and carries no field the schema does not declare, and a field a message
leaves out is one its schema declares optional (the validator); the metadata records run, scenario
and realtime; the URDF and every *.hgrm of the folder are attached as they are; the message counts
are the CSV row counts; every value of every message equals the CSV's (controller.f64's, for a
run that logged in binary rows; floats bit for bit; the
latencies as bench::summary::latency_samples computes them, absent where it has none);
log_time = publish_time as the run metadata's time_base says; messages in log-time order.
/robot_description holds the URDF; /tf has one FrameTransforms per telemetry row whose tree has
every URDF link once, rooted at `world`. The committed layouts (docs/foxglove/space_arm.json,
docs/plotjuggler/space_arm_run.xml) name only series the recording has.

--partial: a run whose processes did not all finish (killed): controller.csv may be missing and the
histograms absent. --unfinished: a file whose writer was killed (no summary, no metadata, no
attachments): its messages are read in order and must be a prefix of the CSV rows.
--tool-fk FILE: a CSV (t_s,x,y,z) of the tool frame's world position by the plant's forward
kinematics for each telemetry row; the tool frame composed from each /tf message must match it to
1e-9 m. --series FILE: names, one a line (the live UDP stream's fields), each of which must be a
series of the recording as PlotJuggler names it once "/" is put in front. Prints one line; exits 1 with the first mismatch.
"""

import array
import csv
import json
import math
import sys
import tomllib
from pathlib import Path

import xml.etree.ElementTree as ElementTree

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.unknown_fields import UnknownFieldSet
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.records import Channel, Message, Schema

DATA_TOPICS = ["/plant/state", "/plant/applied", "/timing", "/controller/step"]
TOPICS = DATA_TOPICS + ["/tf", "/robot_description"]
JOINTS = 6
TOOL_FRAME = "tool0"
WORLD_FRAME = "world"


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


def read_f64_rows(path, required):
    """read_csv of a log in binary rows (controller.f64, `launch --f64-log`): its CSV header line,
    then each row's numbers as little-endian f64. A cut last row is not a row. The cells are the
    numbers' repr(), which reads back to the same float; the cycle and the status, whole numbers
    stored as exact floats, as the integers the CSV has."""
    if not path.exists():
        if required:
            fail(f"{path.name} is missing")
        return None
    data = path.read_bytes()
    end = data.find(b"\n")
    if end < 0:
        fail(f"{path.name} has no header")
    header = data[:end].decode("ascii").split(",")
    body = data[end + 1:]
    width = len(header)
    values = array.array("d")
    values.frombytes(body[: len(body) // (8 * width) * 8 * width])
    if sys.byteorder != "little":
        values.byteswap()
    whole = {header.index(name) for name in ("cycle", "status") if name in header}
    cell = lambda j, v: str(int(v)) if j in whole and v.is_integer() else repr(v)
    rows = [[cell(j, v) for j, v in enumerate(values[i:i + width])] for i in range(0, len(values), width)]
    return header, rows


def read_controller_log(run_dir, required):
    """controller.f64 where the run logged in binary rows, else controller.csv."""
    binary = run_dir / "controller.f64"
    if binary.exists():
        return read_f64_rows(binary, required)
    return read_csv(run_dir / "controller.csv", required)


class Decoder:
    """Decodes one channel's messages with the descriptors of its schema; checks them strictly."""

    def __init__(self, schema, channel):
        if schema.encoding != "protobuf":
            fail(f"channel {channel.topic}: schema encoding {schema.encoding!r}, not protobuf")
        if channel.message_encoding != "protobuf":
            fail(f"channel {channel.topic}: message encoding {channel.message_encoding!r}, not protobuf")
        files = descriptor_pb2.FileDescriptorSet()
        try:
            files.ParseFromString(schema.data)
            pool = descriptor_pool.DescriptorPool()
            for file in files.file:
                pool.Add(file)
            descriptor = pool.FindMessageTypeByName(schema.name)
        except Exception as e:  # the descriptor pool's own errors differ between versions
            fail(f"channel {channel.topic}: schema {schema.name!r} is not a valid FileDescriptorSet: {e}")
        self.topic = channel.topic
        self.cls = message_factory.GetMessageClass(descriptor)

    def decode(self, data, at):
        message = self.cls()
        try:
            message.ParseFromString(data)
        except Exception as e:
            fail(f"{at}: does not decode as {self.cls.DESCRIPTOR.full_name}: {e}")
        return plain(message, at)


def plain(message, at):
    """The message as dicts and lists, an absent optional field as None; fails on a field the
    schema does not declare, or on a message field left out that is not declared optional."""
    if len(UnknownFieldSet(message)):
        fail(f"{at}: fields the schema does not declare")
    out = {}
    for field in message.DESCRIPTOR.fields:
        value = getattr(message, field.name)
        if field.is_repeated:
            if field.type == field.TYPE_MESSAGE:
                out[field.name] = [plain(v, f"{at}.{field.name}[{i}]") for i, v in enumerate(value)]
            else:
                out[field.name] = list(value)
        elif field.has_presence and not message.HasField(field.name):
            out[field.name] = None
        elif field.type == field.TYPE_MESSAGE:
            out[field.name] = plain(value, f"{at}.{field.name}")
        else:
            out[field.name] = value
    return out


def optional_fields(decoder):
    return {f.name for f in decoder.cls.DESCRIPTOR.fields if f.has_presence and f.type != f.TYPE_MESSAGE}


def same_float(got, cell, at):
    expected = float(cell)
    if isinstance(got, bool) or not isinstance(got, float):
        fail(f"{at}: CSV {cell!r} but message has {got!r}")
    if math.isnan(expected):
        if not math.isnan(got):
            fail(f"{at}: CSV {cell!r} but message has {got!r}")
        return
    if got != expected or math.copysign(1.0, got) != math.copysign(1.0, expected):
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


def quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def rotate(q, v):
    w, x, y, z = q
    _, rx, ry, rz = quat_mul(quat_mul(q, (0.0, *v)), (w, -x, -y, -z))
    return (rx, ry, rz)


def urdf_links(text, at):
    try:
        robot = ElementTree.fromstring(text)
    except ElementTree.ParseError as e:
        fail(f"{at}: the URDF does not parse as XML: {e}")
    return sorted(link.get("name") for link in robot.findall("link"))


def check_tf(msg, links, at):
    """The tree of one FrameTransforms message: every URDF link a child once, rooted at world.
    Returns the world position of the tool frame, composed along the tree."""
    parents = {}
    for i, t in enumerate(msg["transforms"]):
        child = t["child_frame_id"]
        if child in parents:
            fail(f"{at}: frame {child!r} has two parents")
        if t["translation"] is None or t["rotation"] is None or t["timestamp"] is None:
            fail(f"{at}.transforms[{i}]: translation, rotation and timestamp must all be set")
        r = t["rotation"]
        q = (r["w"], r["x"], r["y"], r["z"])
        if abs(sum(c * c for c in q) - 1.0) > 1e-12:
            fail(f"{at}.transforms[{i}]: rotation {q} is not a unit quaternion")
        v = t["translation"]
        parents[child] = (t["parent_frame_id"], q, (v["x"], v["y"], v["z"]))
    if sorted(parents) != links:
        fail(f"{at}: child frames {sorted(parents)} are not the URDF's links {links}")
    frame, q, p = TOOL_FRAME, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    for _ in range(len(parents) + 1):
        if frame == WORLD_FRAME:
            return p
        parent, qp, tp = parents[frame]
        p = tuple(a + b for a, b in zip(tp, rotate(qp, p)))
        q = quat_mul(qp, q)
        frame = parent
    fail(f"{at}: the tool frame does not reach {WORLD_FRAME!r}")


def series_names(topic, value, prefix=None):
    """Every plottable leaf of a decoded message, as PlotJuggler names it (topic/field[i])."""
    prefix = topic if prefix is None else prefix
    if isinstance(value, dict):
        for key, sub in value.items():
            yield from series_names(topic, sub, f"{prefix}/{key}")
    elif isinstance(value, list):
        for i, sub in enumerate(value):
            yield from series_names(topic, sub, f"{prefix}[{i}]")
    else:
        yield prefix


def check_series(first_messages, names_file):
    """Every name in `names_file` (one a line, as the live UDP stream's fields are named) is a
    series of the recording once PlotJuggler puts its "/" in front."""
    names = set()
    for topic, msg in first_messages.items():
        names.update(series_names(topic, msg))
    wanted = [n for n in names_file.read_text().split("\n") if n]
    for name in wanted:
        if "/" + name not in names:
            fail(f"live field {name!r} is no series of the recording (/{name})")
    return len(wanted)


def check_layouts(first_messages):
    """The committed viewer layouts name only series the recording has: every Foxglove Plot path
    (/topic.field[i], modifiers such as .@negative aside) and every PlotJuggler curve."""
    names = set()
    for topic, msg in first_messages.items():
        names.update(series_names(topic, msg))
    root = Path(__file__).resolve().parents[2]
    foxglove = json.loads((root / "docs/foxglove/space_arm.json").read_text())
    checked = 0
    for panel, config in foxglove["configById"].items():
        for path in config.get("paths", []):
            value = path["value"]
            topic, _, fields = value.partition(".")
            fields = ".".join(f for f in fields.split(".") if not f.startswith("@"))
            name = topic + "/" + fields.replace(".", "/")
            if name not in names:
                fail(f"docs/foxglove/space_arm.json {panel}: {value!r} is no series of the recording")
            checked += 1
        for layer in config.get("layers", {}).values():
            if layer.get("sourceType") == "topic" and layer.get("topic") not in first_messages:
                fail(f"docs/foxglove/space_arm.json {panel}: layer topic {layer.get('topic')!r} is not recorded")
    if not checked:
        fail("docs/foxglove/space_arm.json has no plot paths")
    xml = ElementTree.parse(root / "docs/plotjuggler/space_arm_run.xml")
    for curve in xml.iter("curve"):
        name = curve.get("name")
        if name.startswith("/") and name not in names:
            fail(f"docs/plotjuggler/space_arm_run.xml: curve {name!r} is no series of the recording")
        checked += 1
    return checked


def read_stream(f):
    """The schemas, channels and messages of a file whose writer was killed, read in order up to
    its last whole record."""
    schemas, channels, messages = {}, {}, []
    try:
        for record in StreamReader(f).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Message):
                messages.append((schemas.get(channels[record.channel_id].schema_id), channels[record.channel_id], record))
    except Exception:  # the cut at the kill: the records before it are what the file holds
        pass
    return schemas, channels, messages


def check(run_dir, partial, unfinished, tool_fk, series_file=None):
    path = run_dir / "run.mcap"
    if not path.exists():
        fail(f"{path} does not exist")
    csvs = {
        "/plant/state": read_csv(run_dir / "telemetry.csv", True),
        "/timing": read_csv(run_dir / "timing.csv", True),
        "/controller/step": read_controller_log(run_dir, not (partial or unfinished)),
    }
    csvs["/plant/applied"] = csvs["/plant/state"]
    csvs["/tf"] = csvs["/plant/state"]
    expect = {"/plant/state": expect_state, "/plant/applied": expect_applied,
              "/controller/step": expect_step, "/timing": expect_timing}
    rows = {t: (csvs[t][1] if csvs[t] else []) for t in DATA_TOPICS + ["/tf"]}
    columns = {t: ({n: i for i, n in enumerate(csvs[t][0])} if csvs[t] else {}) for t in DATA_TOPICS + ["/tf"]}
    fk = read_csv(tool_fk, True) if tool_fk else None

    with open(path, "rb") as f:
        metadata, attached = {}, {}
        if unfinished:
            schemas, channels, messages = read_stream(f)
        else:
            reader = make_reader(f, validate_crcs=True)
            summary = reader.get_summary()
            if summary is None:
                fail("no summary section")
            if summary.statistics is None:
                fail("the summary section has no statistics")
            if not summary.chunk_indexes:
                fail("no chunk indexes: the file is not chunked")
            schemas, channels = summary.schemas, summary.channels
            metadata = {m.name: m.metadata for m in reader.iter_metadata()}
            attached = {a.name: a for a in reader.iter_attachments()}
            messages = reader.iter_messages(log_time_order=False)

        # Channels and schemas.
        decoders = {}
        for channel in channels.values():
            if channel.topic in decoders:
                fail(f"two channels of topic {channel.topic}")
            schema = schemas.get(channel.schema_id)
            if schema is None:
                fail(f"channel {channel.topic} has no schema")
            decoders[channel.topic] = Decoder(schema, channel)
        if sorted(decoders) != sorted(TOPICS):
            fail(f"topics {sorted(decoders)} are not {sorted(TOPICS)}")
        if decoders["/tf"].cls.DESCRIPTOR.full_name != "foxglove.FrameTransforms":
            fail(f"/tf is {decoders['/tf'].cls.DESCRIPTOR.full_name}, not foxglove.FrameTransforms")
        timing_optional = optional_fields(decoders["/timing"])
        want_optional = {"round_trip_ns", "compute_ns", "sensor_one_way_ns", "torque_one_way_ns", "wake_lateness_ns"}
        if timing_optional != want_optional:
            fail(f"/timing declares {sorted(timing_optional)} optional, not {sorted(want_optional)}")

        run = metadata.get("run", {})
        urdf_text = None
        if not unfinished:
            stats = summary.statistics
            by_topic = {c.topic: c for c in channels.values()}
            expected_counts = {t: len(rows[t]) for t in rows}
            expected_counts["/robot_description"] = 1 if rows["/plant/state"] or rows["/timing"] else 0
            for topic in TOPICS:
                count = stats.channel_message_counts.get(by_topic[topic].id, 0)
                if count != expected_counts[topic]:
                    fail(f"{topic}: {count} messages in the statistics, expected {expected_counts[topic]}")
            for name in ["run", "scenario", "realtime"]:
                if name not in metadata:
                    fail(f"no metadata record {name!r} (have {sorted(metadata)})")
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
                if run.get(f"messages {topic}") != str(expected_counts[topic]):
                    fail(f"metadata run: messages {topic} = {run.get(f'messages {topic}')!r}")
            # The URDF the scenario names: attached as it is, and the text of /robot_description.
            model = tomllib.loads(scenario["toml"]).get("plant", {}).get("model")
            urdf_path = Path(model) if Path(model).is_absolute() else scenario_path.parent / model
            urdf_text = urdf_path.read_text()
            hgrm = sorted(p for p in run_dir.glob("*.hgrm"))
            if not hgrm and not partial:
                fail("the run folder has no *.hgrm histograms")
            if sorted(attached) != sorted([urdf_path.name] + [p.name for p in hgrm]):
                fail(f"attachments {sorted(attached)} are not the URDF and the folder's {[p.name for p in hgrm]}")
            for p in hgrm:
                a = attached[p.name]
                if a.data != p.read_bytes() or a.media_type != "text/plain":
                    fail(f"attachment {p.name} differs from the file (or is not text/plain)")
            if attached[urdf_path.name].data != urdf_path.read_bytes():
                fail(f"attachment {urdf_path.name} differs from {urdf_path}")

        # Log times: the run's time base (a killed writer never wrote the metadata: then the
        # times are only checked to be in order).
        time_base = run.get("time_base")
        period_ns = int(run.get("period_ns", 0))
        wake = {}
        if csvs["/timing"]:
            header = csvs["/timing"][0]
            ci, wi = header.index("cycle"), header.index("wake_ns")
            wake = {int(r[ci]): int(r[wi]) for r in csvs["/timing"][1]}
        if not unfinished:
            if time_base not in ("simulated", "clock_monotonic"):
                fail(f"metadata run: unknown time_base {time_base!r}")
            if (time_base == "simulated") != (run["mode"] == "lockstep"):
                fail(f"metadata run: time_base {time_base} in mode {run['mode']}")
        extrapolated = set()

        # Every message, in file order.
        index = {t: 0 for t in TOPICS}
        last_time = -1
        links = None
        worst_fk = 0.0
        first_messages = {}
        for _, channel, message in messages:
            topic = channel.topic
            i = index[topic]
            index[topic] += 1
            at = f"{topic} message {i}"
            msg = decoders[topic].decode(message.data, at)
            first_messages.setdefault(topic, msg)
            if message.log_time < last_time:
                fail(f"{at}: log time {message.log_time} before the previous message's {last_time}")
            last_time = message.log_time
            if message.publish_time != message.log_time:
                fail(f"{at}: publish_time {message.publish_time} != log_time {message.log_time}")
            if topic == "/robot_description":
                if i > 0:
                    fail(f"{at}: more than one URDF")
                if urdf_text is not None and msg["data"] != urdf_text:
                    fail(f"{at}: the URDF text differs from the scenario's model file")
                links = urdf_links(msg["data"], at)
                continue
            if i >= len(rows[topic]):
                fail(f"{at}: more messages than CSV rows")
            row, col = rows[topic][i], columns[topic]
            cell = lambda name: row[col[name]]
            if topic == "/tf":
                if links is None:
                    fail(f"{at}: before /robot_description")
                tool = check_tf(msg, links, at)
                for t in msg["transforms"]:
                    stamp = t["timestamp"]
                    if stamp["seconds"] * 10**9 + stamp["nanos"] != message.log_time:
                        fail(f"{at}: transform timestamp {stamp} is not the log time {message.log_time}")
                if fk is not None:
                    want_t, *want = fk[1][i]
                    if want_t != cell("t_s"):
                        fail(f"{at}: --tool-fk row {i} is of t = {want_t}, telemetry of {cell('t_s')}")
                    error = math.dist(tool, [float(v) for v in want])
                    worst_fk = max(worst_fk, error)
                    if error > 1e-9:
                        fail(f"{at}: tool frame composed from /tf at {tool}, forward kinematics {want}: {error:.3e} m apart")
            else:
                expect[topic](msg, cell, at)
            cycle = i if topic.startswith("/plant/") or topic == "/tf" else int(cell("cycle"))
            if time_base == "simulated":
                want_time = cycle * period_ns
            elif cycle in wake:
                want_time = wake[cycle]
            else:
                extrapolated.add(cycle)
                want_time = None
            if time_base is not None and want_time is not None and message.log_time != want_time:
                fail(f"{at}: log time {message.log_time}, expected {want_time} (cycle {cycle}, {time_base})")
        if unfinished:
            # The cut may fall between a cycle's /plant/state and its /tf, not anywhere else.
            states, frames = index["/plant/state"], index["/tf"]
            if states == 0 or frames not in (states, states - 1) or index["/robot_description"] != 1:
                fail(f"an unfinished file with {states} states, {frames} /tf messages and "
                     f"{index['/robot_description']} URDF(s)")
        else:
            for topic in rows:
                if index[topic] != len(rows[topic]):
                    fail(f"{topic}: {index[topic]} messages read, the CSV has {len(rows[topic])} rows")
            if str(len(extrapolated)) != run.get("log_time_extrapolated_cycles"):
                fail(f"{len(extrapolated)} cycles without a wake-up, metadata says {run.get('log_time_extrapolated_cycles')!r}")
        if fk is not None and len(fk[1]) != len(rows["/plant/state"]):
            fail(f"--tool-fk has {len(fk[1])} rows, telemetry.csv {len(rows['/plant/state'])}")

    # An answered cycle has every latency: the layouts are checked against one.
    layout_series = check_layouts(first_messages) if not unfinished else 0
    live_names = check_series(first_messages, series_file) if series_file else 0
    counts = ", ".join(f"{t} {index[t]}" for t in TOPICS)
    kind = "unfinished; its messages are a prefix of the CSV rows" if unfinished else "messages equal the CSV rows"
    tool = f"; tool frame from /tf within {worst_fk:.1e} m of forward kinematics" if fk is not None else ""
    layouts = f"; {layout_series} layout series found" if layout_series else ""
    layouts += f"; {live_names} live field names found" if live_names else ""
    print(f"check_mcap: OK {path}: {counts} {kind}; time base {time_base}{tool}{layouts}; "
          f"metadata {', '.join(sorted(metadata))}; {len(attached)} attachment(s)")


def main(argv):
    argv = list(argv[1:])
    options = {}
    for option in ["--tool-fk", "--series"]:
        if option in argv:
            at = argv.index(option)
            if at + 1 >= len(argv):
                print(__doc__, file=sys.stderr)
                return 2
            options[option] = Path(argv[at + 1])
            del argv[at:at + 2]
    args = [a for a in argv if not a.startswith("--")]
    flags = [a for a in argv if a.startswith("--")]
    if len(args) != 1 or any(f not in ("--partial", "--unfinished") for f in flags):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        check(Path(args[0]), "--partial" in flags, "--unfinished" in flags, options.get("--tool-fk"),
              options.get("--series"))
    except Mismatch as e:
        print(f"check_mcap: FAIL {args[0]}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
