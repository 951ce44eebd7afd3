#!/usr/bin/env python3
"""A complete cobot agent (agent protocol v1, see AGENTS.md), standard library only.

A greedy cook for either seat: with empty hands it walks to the nearest item
on the floor (by breadth-first search around walls and its partner) and
picks it up; holding one, it walks to the nearest goal and delivers it.
Blocked by its partner a few steps in a row, it gives way: it steps to the
nearest cell off the way its partner is likely to take and waits there a
few steps.

    cobot sim 06-narrow-corridor --human exec:"python3 assets/example_agent.py"
    cobot sim 06-narrow-corridor --model exec:"python3 assets/example_agent.py" --human goal

It talks JSON Lines on stdin/stdout and writes its notes to stderr (which
cobot sends to its log). Options: --name NAME (the name it gives cobot).
"""

import json
import random
import sys
from collections import deque

MOVES = {"up": (0, -1), "down": (0, 1), "left": (-1, 0), "right": (1, 0)}


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


class Kitchen:
    """The fixed part of a level: its walls and size, from the start message."""

    def __init__(self, level):
        self.rows = level["map"]
        self.height = len(self.rows)
        self.width = len(self.rows[0]) if self.rows else 0

    def free(self, x, y):
        return 0 <= x < self.width and 0 <= y < self.height and self.rows[y][x] != "#"

    def way(self, start, targets, blocked=None):
        """A shortest way from `start` to the nearest of `targets` as a list of
        (cell, move) pairs (empty when already there), avoiding the cell
        `blocked`; None when no target can be reached."""
        if start in targets:
            return []
        came = {start: None}
        queue = deque([start])
        while queue:
            cell = queue.popleft()
            for word, (dx, dy) in MOVES.items():
                nxt = (cell[0] + dx, cell[1] + dy)
                if nxt in came or nxt == blocked or not self.free(*nxt):
                    continue
                came[nxt] = (cell, word)
                if nxt in targets:
                    way = []
                    while came[nxt] is not None:
                        way.append((nxt, came[nxt][1]))
                        nxt = came[nxt][0]
                    return way[::-1]
                queue.append(nxt)
        return None


class Cook:
    def __init__(self, start):
        self.kitchen = Kitchen(start["level"])
        self.rng = random.Random(start["seed"])
        self.seat = start["seat"]
        # Blocked this many steps in a row, the cook gives way (the human
        # seat a step later than the robot, so that two of these never
        # give way to each other for good).
        self.patience = 2 if self.seat == "robot" else 3
        self.blocked = 0
        self.before = None
        self.refuge = None
        self.waiting = 0

    def targets(self, cook, items, other):
        if cook["holding"]:
            return {(g["x"], g["y"]) for g in self.goals}
        # Leave the other cook the item it stands on.
        return {c for c in items if c != other} or set(items)

    def act(self, obs):
        self.goals = obs["goals"]
        me = (obs["me"]["x"], obs["me"]["y"])
        partner = obs["partner"]
        other = (partner["x"], partner["y"]) if partner else None
        last = obs["last"]
        # A move that left us where we were: the partner stood in the way.
        if last and last["me"] in MOVES and self.before == me:
            self.blocked += 1
        else:
            self.blocked = 0
        self.before = me
        items = [(i["x"], i["y"]) for i in obs["items"]]
        targets = self.targets(obs["me"], items, other)
        if not targets:
            # Nothing left to fetch: out of the partner's way (and off the goals).
            refuge = self.find_refuge(me, other, partner, items) if other else None
            way = self.kitchen.way(me, {refuge}, other) if refuge else None
            return way[0][1] if way else "wait"
        if me in targets and self.refuge is None:
            return "interact"
        # Give way to a partner that has work to do; one with none has to
        # give way itself.
        busy = partner is not None and (partner["holding"] or obs["items"])
        if self.blocked >= self.patience and busy:
            self.refuge = self.find_refuge(me, other, partner, items)
            self.waiting = 3
        if self.refuge is not None:
            return self.give_way(me, other)
        way = self.kitchen.way(me, targets, other) or self.kitchen.way(me, targets)
        return way[0][1] if way else "wait"

    def find_refuge(self, me, other, partner, items):
        """The nearest cell off the way the partner is likely to take (to its
        nearest item, or goal when it holds one)."""
        theirs = self.kitchen.way(other, self.targets(partner, items, me)) or []
        goals = {(g["x"], g["y"]) for g in self.goals}
        avoid = {cell for cell, _ in theirs} | {other} | goals
        cells = {(x, y) for y in range(self.kitchen.height) for x in range(self.kitchen.width)
                 if self.kitchen.free(x, y) and (x, y) not in avoid}
        way = self.kitchen.way(me, cells, other)
        if way is None:
            return None
        return way[-1][0] if way else me

    def give_way(self, me, other):
        if me == self.refuge:
            self.waiting -= 1
            if self.waiting <= 0:
                self.refuge = None
            return "wait"
        way = self.kitchen.way(me, {self.refuge}, other)
        if not way:
            self.refuge = None
            return "wait"
        return way[0][1]


def main():
    name = "example-agent 1.0"
    if "--name" in sys.argv:
        name = sys.argv[sys.argv.index("--name") + 1]
    cook = None
    for line in sys.stdin:
        msg = json.loads(line)
        if msg["type"] == "start":
            cook = Cook(msg)
            print(f"{name}: {cook.seat} on {msg['level']['name']!r}, seed {msg['seed']}", file=sys.stderr)
            send({"name": name})
        elif msg["type"] == "step":
            send({"action": cook.act(msg)})
        elif msg["type"] == "end":
            print(f"{name}: {msg['outcome']} in T={msg['T']}", file=sys.stderr)
            return


if __name__ == "__main__":
    main()
