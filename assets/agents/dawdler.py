#!/usr/bin/env python3
"""An outside human for cobot (agent protocol v1): the dawdler.

It fetches first the item nearest to a goal (the quick ones first), and
strolls: on one step in six it makes a random move instead (drawn with a
generator seeded by the episode seed). When its move fails it waits two
steps before it tries again. With nothing left to fetch it steps off the
goal and waits.

    cobot sim 11-pantry --human "exec:python3 assets/agents/dawdler.py"
"""

import random

import kitchen


class Dawdler:
    name = "dawdler 1"

    def start(self, msg):
        self.kitchen = kitchen.Kitchen(msg)
        self.rng = random.Random(msg.get("seed", 0))
        self.prev = None
        self.waiting = 0

    def act(self, msg):
        k, me = self.kitchen, kitchen.pos(msg["me"])
        blocked = kitchen.was_blocked(k, self.prev, msg)
        self.prev = me
        if blocked:
            self.waiting = 2
        if self.waiting > 0:
            self.waiting -= 1
            return "wait"
        goals = [kitchen.pos(g) for g in msg["goals"]]
        if self.rng.random() < 1 / 6:
            return self.rng.choice(list(kitchen.MOVES))
        if msg["me"]["holding"] is not None:
            return k.step_toward(me, kitchen.nearest_goal(k, me, goals))
        to_goal = lambda p: min(k.dist(p, g) for g in goals if k.dist(p, g) is not None)
        items = [(i["x"], i["y"]) for i in msg["items"] if k.dist(me, (i["x"], i["y"])) is not None]
        if items:
            return k.step_toward(me, min(items, key=lambda p: (to_goal(p), p)))
        partner = kitchen.pos(msg["partner"]) if msg.get("partner") else None
        if me in goals:
            for a in kitchen.MOVES:
                q = k.target(me, a)
                if q not in (me, partner) and q not in goals:
                    return a
        return "wait"


if __name__ == "__main__":
    kitchen.run(Dawdler())
