#!/usr/bin/env python3
"""Paired t intervals from `cobot study report --means`, computed with the
Python standard library only: an independent check of the report's
participant-level analysis (tests/study.rs runs it).

Reads the means CSV (participant, condition, measure, mean, trials) and
prints one JSON object per measure and pair of conditions (in order of
first appearance): a, b, measure, n, mean, low, high of the 95% CI of the
mean paired difference a - b, with the t quantile found by bisection on
the t CDF integrated numerically (Simpson's rule on the density)."""

import csv
import json
import math
import statistics
import sys


def t_pdf(x, df):
    c = math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)) / math.sqrt(df * math.pi)
    return c * (1 + x * x / df) ** (-(df + 1) / 2)


def t_cdf(x, df, steps=2000):
    # P(T <= x) for x >= 0: 1/2 plus the integral of the density from 0 to x.
    h = x / steps
    s = t_pdf(0, df) + t_pdf(x, df)
    for i in range(1, steps):
        s += (4 if i % 2 else 2) * t_pdf(i * h, df)
    return 0.5 + s * h / 3


def t975(df):
    lo, hi = 0.0, 100.0
    for _ in range(45):
        mid = (lo + hi) / 2
        if t_cdf(mid, df) < 0.975:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def main(path):
    means = {}
    conditions, measures = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            c, m = row["condition"], row["measure"]
            if c not in conditions:
                conditions.append(c)
            if m not in measures:
                measures.append(m)
            means[(m, c, row["participant"])] = float(row["mean"])
    participants = sorted({p for (_, _, p) in means})
    for m in measures:
        for i, a in enumerate(conditions):
            for b in conditions[i + 1:]:
                d = [means[(m, a, p)] - means[(m, b, p)] for p in participants if (m, a, p) in means and (m, b, p) in means]
                n = len(d)
                mean = statistics.fmean(d)
                half = t975(n - 1) * statistics.stdev(d) / math.sqrt(n)
                print(json.dumps({"a": a, "b": b, "measure": m, "n": n, "mean": mean, "low": mean - half, "high": mean + half}))


if __name__ == "__main__":
    main(sys.argv[1])
