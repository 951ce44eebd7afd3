#!/usr/bin/env python3
"""An agent that misbehaves on purpose, for tests/agents.rs.

    misbehave.py KIND [AT]

plays `wait` until step AT (default 2), then: `slow` (never replies), `crash`
(raises), `exit` (exits quietly with status 3), `json` (a line that is not
JSON), `unknown` (an unknown action), `missing` (no action), `flood` (1 MB
on one line), `deaf` (stops reading its stdin and keeps writing replies),
`start` (never answers start). Notes go to stderr.
"""
import json
import sys
import time

kind = sys.argv[1]
at = int(sys.argv[2]) if len(sys.argv) > 2 else 2


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


for line in sys.stdin:
    msg = json.loads(line)
    if msg["type"] == "start":
        print(f"misbehave {kind}: started", file=sys.stderr, flush=True)
        if kind == "start":
            time.sleep(600)
        send({"name": f"misbehave-{kind}"})
        continue
    if msg["type"] == "end":
        break
    if msg["t"] < at:
        send({"action": "wait"})
        continue
    print(f"misbehave {kind}: now at t={msg['t']}", file=sys.stderr, flush=True)
    if kind == "slow":
        time.sleep(600)
    elif kind == "crash":
        raise RuntimeError("the agent crashed on purpose")
    elif kind == "exit":
        sys.exit(3)
    elif kind == "json":
        sys.stdout.write("up\n")
        sys.stdout.flush()
    elif kind == "unknown":
        send({"action": "jump"})
    elif kind == "missing":
        send({"move": "up"})
    elif kind == "flood":
        sys.stdout.write("x" * (1 << 20))
        sys.stdout.flush()
        time.sleep(600)
    elif kind == "deaf":
        while True:
            send({"action": "wait"})
    else:
        sys.exit(f"unknown kind {kind}")
