#!/usr/bin/env python3
"""An outside human for cobot (agent protocol v1): the reader.

It takes the items in reading order (the top row first, left to right),
not the nearest, and walks a shortest way trying its moves in the order
right, down, left, up. When its move fails it waits a step and tries again;
after three failed moves in a row it steps sideways (a free cell that is
not where it came from, drawn with a generator seeded by the episode seed),
then goes on. With nothing left to fetch it steps off the goal and waits.

    cobot sim 14-doorway --human "exec:python3 assets/agents/reader.py"
"""

import random

import kitchen

ORDER = ("right", "down", "left", "up")


class Reader:
    name = "reader 1"

    def start(self, msg):
        self.kitchen = kitchen.Kitchen(msg)
        self.rng = random.Random(msg.get("seed", 0))
        self.prev = None
        self.failed = 0

    def act(self, msg):
        k, me = self.kitchen, kitchen.pos(msg["me"])
        blocked = kitchen.was_blocked(k, self.prev, msg)
        if blocked:
            self.failed += 1
        elif msg.get("last") and msg["last"]["me"] in kitchen.MOVES:
            self.failed = 0
        self.prev = me
        partner = kitchen.pos(msg["partner"]) if msg.get("partner") else None
        if self.failed >= 3:
            self.failed = 0
            sides = [a for a in kitchen.MOVES if k.target(me, a) not in (me, partner)]
            if sides:
                return self.rng.choice(sides)
        if blocked:
            return "wait"
        if msg["me"]["holding"] is not None:
            return k.step_toward(me, kitchen.nearest_goal(k, me, [kitchen.pos(g) for g in msg["goals"]]), ORDER)
        items = sorted((i["y"], i["x"]) for i in msg["items"] if k.dist(me, (i["x"], i["y"])) is not None)
        if items:
            y, x = items[0]
            return k.step_toward(me, (x, y), ORDER)
        goals = {kitchen.pos(g) for g in msg["goals"]}
        if me in goals:
            for a in ORDER:
                q = k.target(me, a)
                if q != me and q not in goals and q != partner:
                    return a
        return "wait"


if __name__ == "__main__":
    kitchen.run(Reader())
