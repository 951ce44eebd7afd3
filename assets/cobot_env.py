#!/usr/bin/env python3
"""cobot as a multi-agent environment, in the shape of PettingZoo's parallel API.

Standard library only: a thin wrapper around `cobot env` (JSON Lines on a pipe,
assets/AGENTS.md, "cobot env"). Agents are "robot" and "human"; actions are the
agent protocol's words ("up", "down", "left", "right", "wait", "interact") or
their indices 0-5 in that order; an observation is the protocol's `step`
message as a dict (both cooks, the items on the floor, the goals, the count
delivered, the last joint action).

    from cobot_env import CobotEnv
    env = CobotEnv(level="06-narrow-corridor")
    observations, infos = env.reset(seed=3)
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)
    env.close()

`CobotEnv(level=..., human="goal")` lets cobot play the human's seat with a
built-in simulated human (then `env.agents` is `["robot"]`): a partner to
train against; `model="bayes"` does the same for the robot's seat.

The reward is -1 for every step, for both agents (a shared reward: an episode's
return is -T). `terminations` is true when every item is delivered,
`truncations` when the level's `max_steps` ran out.

Run as a script, `python3 cobot_env.py --bench 20000` measures the steps per
second of a random agent through this wrapper.
"""

import json
import os
import random
import shutil
import subprocess
import sys

ACTIONS = ("up", "down", "left", "right", "wait", "interact")
AGENTS = ("robot", "human")


class CobotEnvError(RuntimeError):
    """cobot refused a request (the message says why) or stopped."""


class Discrete:
    """The action space: n actions, sampled from a seeded generator."""

    def __init__(self, n, seed=None):
        self.n = n
        self._rng = random.Random(seed)

    def seed(self, seed):
        self._rng.seed(seed)

    def sample(self):
        return ACTIONS[self._rng.randrange(self.n)]

    def contains(self, action):
        return action in ACTIONS or (isinstance(action, int) and 0 <= action < self.n)

    def __repr__(self):
        return f"Discrete({self.n})"


def find_binary(binary=None):
    """The cobot binary: `binary`, $COBOT, or `cobot` on PATH."""
    for candidate in (binary, os.environ.get("COBOT"), shutil.which("cobot")):
        if candidate:
            return candidate
    raise CobotEnvError("cobot not found: put it on PATH, set $COBOT, or pass binary=PATH")


class CobotEnv:
    """A kitchen of cobot as a parallel multi-agent environment."""

    metadata = {"name": "cobot_v1", "render_modes": []}
    possible_agents = list(AGENTS)

    def __init__(self, level="01-first-salad", binary=None, human=None, model=None,
                 collisions=None, solve=False, extra_args=()):
        """`level`: a shipped level's name, a level file, or a dict
        `{"gen": {"items": 5, "style": "corridor", "seed": 9}}`.
        `human` / `model`: cobot plays that seat with a built-in player.
        `solve`: compute T* at reset (infos carry "T*", and "C" at the end)."""
        self.level = level
        self.collisions = collisions
        self.solve = solve
        command = [find_binary(binary), "env"]
        if human is not None:
            command += ["--human", human]
        if model is not None:
            command += ["--model", model]
        command += list(extra_args)
        self._proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True, bufsize=1)
        self._yours = [a for a, builtin in zip(AGENTS, (model, human)) if builtin is None]
        self._spaces = {a: Discrete(len(ACTIONS)) for a in AGENTS}
        self.agents = []
        self.level_info = None

    def action_space(self, agent):
        return self._spaces[agent]

    def _request(self, request):
        if self._proc.poll() is not None:
            raise CobotEnvError(f"cobot env has stopped: {self._proc.stderr.read().strip()}")
        try:
            self._proc.stdin.write(json.dumps(request) + "\n")
            self._proc.stdin.flush()
        except BrokenPipeError:
            raise CobotEnvError(f"cobot env has stopped: {self._proc.stderr.read().strip()}") from None
        line = self._proc.stdout.readline()
        if not line:
            raise CobotEnvError(f"cobot env has stopped: {self._proc.stderr.read().strip()}")
        answer = json.loads(line)
        if "error" in answer:
            raise CobotEnvError(answer["error"])
        return answer

    def reset(self, seed=None, options=None):
        """A new episode: (observations, infos) of the seats you play."""
        request = {"level": self.level, "seed": 0 if seed is None else int(seed)}
        if self.collisions is not None:
            request["collisions"] = self.collisions
        if self.solve:
            request["solve"] = True
        if options and "level" in options:
            request["level"] = options["level"]
        if seed is not None:
            for i, a in enumerate(AGENTS):
                self._spaces[a].seed(int(seed) * 2 + i)
        answer = self._request({"reset": request})
        self.level_info = answer["level"]
        self.agents = list(self._yours)
        info = {"level": answer["level"]["name"], "seats": answer["seats"]}
        if "T*" in answer:
            info["T*"] = answer["T*"]
        return ({a: answer["observations"][a] for a in self.agents}, {a: dict(info) for a in self.agents})

    def step(self, actions):
        """One timestep, both cooks at once: (observations, rewards,
        terminations, truncations, infos), each a dict over your agents."""
        step = {}
        for a in self._yours:
            if a not in actions:
                raise CobotEnvError(f"no action for {a}")
            act = actions[a]
            step[a] = ACTIONS[act] if isinstance(act, int) else act
        answer = self._request({"step": step})
        agents = self.agents
        done = answer["done"]
        success = answer["outcome"] == "success"
        info = {"t": answer["t"], "events": answer["events"], "actions": answer["actions"]}
        if "C" in answer:
            info["C"] = answer["C"]
        if done:
            self.agents = []
        return (
            {a: answer["observations"][a] for a in agents},
            {a: answer["reward"] for a in agents},
            {a: done and success for a in agents},
            {a: done and not success for a in agents},
            {a: dict(info) for a in agents},
        )

    def close(self):
        if self._proc.poll() is None:
            self._proc.stdin.close()
            try:
                self._proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        for stream in (self._proc.stdout, self._proc.stderr):
            stream.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _bench(steps, level, binary):
    import time
    env = CobotEnv(level=level, binary=binary)
    env.reset(seed=0)
    started = time.perf_counter()
    episodes = 1
    for _ in range(steps):
        if not env.agents:
            env.reset(seed=episodes)
            episodes += 1
        env.step({a: env.action_space(a).sample() for a in env.agents})
    elapsed = time.perf_counter() - started
    env.close()
    print(f"cobot_env.py --bench {steps} on {level}: {episodes} episodes, "
          f"{steps / elapsed:.0f} steps/s ({elapsed:.2f} s) through the Python wrapper")


if __name__ == "__main__":
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", type=int, metavar="STEPS", required=True,
                        help="steps of a random agent to time")
    parser.add_argument("--level", default="06-narrow-corridor")
    parser.add_argument("--binary", default=None)
    ns = parser.parse_args()
    _bench(ns.bench, ns.level, ns.binary)
    sys.exit(0)
