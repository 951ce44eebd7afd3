"""What the outside humans of assets/agents share: the agent protocol v1 loop
(assets/AGENTS.md; JSON Lines on stdin/stdout) and walking the kitchen by
breadth-first search. Standard library only.

An agent is a class with `name`, `start(msg)` and `act(msg) -> action word`;
`run(agent)` plays it until `end` or the end of stdin.
"""

import json
import sys
from collections import deque

MOVES = {"up": (0, -1), "down": (0, 1), "left": (-1, 0), "right": (1, 0)}


def run(agent):
    """Answers cobot's messages, one JSON object a line, until `end`."""
    for line in sys.stdin:
        line = line.strip()
        if not line:
            continue
        msg = json.loads(line)
        kind = msg.get("type")
        if kind == "start":
            agent.start(msg)
            reply = {"name": agent.name}
        elif kind == "step":
            reply = {"action": agent.act(msg)}
        elif kind == "end":
            return
        else:
            continue
        sys.stdout.write(json.dumps(reply) + "\n")
        sys.stdout.flush()


class Kitchen:
    """The level's map: walls, and walking distances by BFS."""

    def __init__(self, start_msg):
        rows = start_msg["level"]["map"]
        self.height = len(rows)
        self.width = max(len(r) for r in rows)
        self.walls = {(x, y) for y, r in enumerate(rows) for x, c in enumerate(r) if c == "#"}
        self._dist = {}

    def free(self, p):
        x, y = p
        return 0 <= x < self.width and 0 <= y < self.height and p not in self.walls

    def target(self, p, action):
        """Where a move leads (the same cell into a wall or off the grid)."""
        if action not in MOVES:
            return p
        dx, dy = MOVES[action]
        q = (p[0] + dx, p[1] + dy)
        return q if self.free(q) else p

    def distances(self, to, avoid=None):
        """Walking distance from every cell to `to` (around `avoid`)."""
        key = (to, avoid)
        if key not in self._dist:
            dist = {to: 0}
            queue = deque([to])
            while queue:
                p = queue.popleft()
                for dx, dy in MOVES.values():
                    q = (p[0] + dx, p[1] + dy)
                    if self.free(q) and q != avoid and q not in dist:
                        dist[q] = dist[p] + 1
                        queue.append(q)
            self._dist[key] = dist
        return self._dist[key]

    def dist(self, a, b):
        return self.distances(b).get(a)

    def step_toward(self, me, to, order=("up", "down", "left", "right"), avoid=None):
        """The first move in `order` on a shortest way to `to`; `interact`
        on it; `wait` when it cannot be reached."""
        if me == to:
            return "interact"
        dist = self.distances(to, avoid)
        here = dist.get(me)
        for a in order:
            q = self.target(me, a)
            if q != me and here is not None and dist.get(q) == here - 1:
                return a
        return "wait"


def pos(cook):
    return (cook["x"], cook["y"])


def nearest_goal(kitchen, me, goals):
    return min(goals, key=lambda g: (kitchen.dist(me, g) if kitchen.dist(me, g) is not None else 1 << 30, g))


def was_blocked(kitchen, prev_me, msg):
    """Whether my last move failed: I tried a move into open floor and
    stayed where I was."""
    last = msg.get("last")
    if not last or prev_me is None:
        return False
    a = last["me"]
    return a in MOVES and kitchen.target(prev_me, a) != prev_me and pos(msg["me"]) == prev_me
