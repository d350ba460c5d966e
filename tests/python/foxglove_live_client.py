#!/usr/bin/env python3
"""A Foxglove WebSocket client (protocol foxglove.sdk.v1, formerly foxglove.websocket.v1; written
from the protocol's specification, not the SDK's code) for `launch --foxglove`: connects,
subscribes to /tf and /plant/state, decodes every message with the protobuf schema the server advertised, and, once the
server closes at the end of the run, compares each /plant/state message with telemetry.csv's row
of its cycle.

    foxglove_live_client.py PORT RUN_DIR EVERY_CYCLES PERIOD_S

Retries the connection for 120 s (the server starts after the launcher's checks). Prints one JSON
line: messages decoded per topic, cycles the run had, and what went wrong, if anything; exits 1
on a mismatch.
"""

import base64
import csv
import json
import struct
import sys
import time
from pathlib import Path

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"
TOPICS = ["/tf", "/plant/state"]
MESSAGE_DATA = 0x01


def message_class(channel):
    """The protobuf class of an advertised channel (its schema is a base64 FileDescriptorSet)."""
    if channel["encoding"] != "protobuf":
        raise ValueError(f"{channel['topic']}: encoding {channel['encoding']!r}, not protobuf")
    files = descriptor_pb2.FileDescriptorSet()
    files.ParseFromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for file in files.file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))


def connect_with_retries(port):
    deadline = time.monotonic() + 120
    while True:
        try:
            return connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], open_timeout=5)
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.01)


def main(argv):
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    port, run_dir, every, period = int(argv[1]), Path(argv[2]), int(argv[3]), float(argv[4])
    decoded = {topic: [] for topic in TOPICS}
    problems = []
    with connect_with_retries(port) as ws:
        classes, subscriptions = {}, {}
        try:
            for frame in ws:
                if isinstance(frame, str):
                    op = json.loads(frame)
                    if op.get("op") != "advertise":
                        continue
                    wanted = []
                    for channel in op["channels"]:
                        if channel["topic"] in TOPICS and channel["topic"] not in classes.values():
                            sid = len(subscriptions) + 1
                            subscriptions[sid] = channel["topic"]
                            classes[sid] = message_class(channel)
                            wanted.append({"id": sid, "channelId": channel["id"]})
                    if wanted:
                        ws.send(json.dumps({"op": "subscribe", "subscriptions": wanted}))
                    continue
                if frame[0] != MESSAGE_DATA:
                    continue
                sid, log_time = struct.unpack_from("<IQ", frame, 1)
                message = classes[sid]()
                message.ParseFromString(frame[13:])
                decoded[subscriptions[sid]].append((log_time, message))
        except ConnectionClosed:
            pass

    # The run is over when the server closes: its files are final.
    with open(run_dir / "telemetry.csv", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    col = {name: i for i, name in enumerate(header)}
    for log_time, state in decoded["/plant/state"]:
        k = round(state.t / period)
        if k % every != 0:
            problems.append(f"/plant/state of cycle {k}, not a multiple of {every}")
        elif k >= len(rows) or float(rows[k][col["q1_rad"]]) != state.q[0]:
            problems.append(f"/plant/state of cycle {k} differs from telemetry.csv")
    for log_time, tf in decoded["/tf"]:
        if len(tf.transforms) != 8:
            problems.append(f"/tf with {len(tf.transforms)} transforms, not 8")
    print(json.dumps({
        "decoded": {topic: len(messages) for topic, messages in decoded.items()},
        "cycles": len(rows),
        "problems": problems[:5],
    }))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
