#!/usr/bin/env python3
"""An outside human for cobot (agent protocol v1): the sidestepper.

A wary person. It fetches the item nearest to it and delivers it to the
nearest goal, but whenever the robot comes next to it (one step away) it
steps to a free cell farther from the robot, or waits when there is none;
after two such steps in a row it goes on regardless. With nothing left to
fetch it keeps away from the goals.

    cobot sim 06-narrow-corridor --human "exec:python3 assets/agents/sidestepper.py"
"""

import kitchen


class Sidestepper:
    name = "sidestepper 1"

    def start(self, msg):
        self.kitchen = kitchen.Kitchen(msg)
        self.shied = 0

    def shy(self, me, robot, goals):
        """A move to a free cell farther from the robot (off the goals when
        it can), or wait."""
        k = self.kitchen
        here = k.dist(me, robot) or 0
        best = None
        for a in ("left", "up", "right", "down"):
            q = k.target(me, a)
            d = k.dist(q, robot)
            if q not in (me, robot) and d is not None and d > here:
                rank = (q in goals, -d)
                if best is None or rank < best[0]:
                    best = (rank, a)
        return best[1] if best else "wait"

    def act(self, msg):
        k, me = self.kitchen, kitchen.pos(msg["me"])
        robot = kitchen.pos(msg["partner"]) if msg.get("partner") else None
        goals = [kitchen.pos(g) for g in msg["goals"]]
        if robot is not None and k.dist(me, robot) == 1 and self.shied < 2:
            self.shied += 1
            return self.shy(me, robot, goals)
        self.shied = 0
        if msg["me"]["holding"] is not None:
            return k.step_toward(me, kitchen.nearest_goal(k, me, goals))
        items = [(k.dist(me, (i["x"], i["y"])), (i["x"], i["y"])) for i in msg["items"]]
        items = sorted(i for i in items if i[0] is not None)
        if items:
            return k.step_toward(me, items[0][1])
        if me in goals:
            return self.shy(me, robot, goals) if robot is not None else "wait"
        return "wait"


if __name__ == "__main__":
    kitchen.run(Sidestepper())
