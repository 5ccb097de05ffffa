"""Stopping once every interval is narrow enough (`--width W`), with intervals that stay valid
under that stopping rule.

Re-computing a fixed-n interval after every batch and stopping when it is narrow is not valid:
each look is another chance for the interval to miss, and stopping exactly when one looks good
selects the misses, so the coverage of the interval one stops at falls below its nominal level.

The procedure here is a union bound over a fixed, geometric schedule of looks (alpha spending
with Bonferroni's inequality; the idea of the "stitched" and "discrete mixture" confidence
sequences, Howard, Ramdas, McAuliffe & Sekhon 2021, Ann. Statist. 49(2), and of repeated
confidence intervals, Jennison & Turnbull 1989, JRSS B 51(3)): the estimate looks only after
n_k = first * 2^k trials (k = 0, 1, ...; the last look at the cap), and at look k uses the exact
Clopper-Pearson interval at level 1 - alpha_k with alpha_k = alpha / ((k + 1)(k + 2)). The
alpha_k sum to alpha, so with probability at least 1 - alpha *every* look's interval covers p at
once, whichever look the rule stops at. The reported interval is the intersection of the
intervals of the looks so far, which holds on the same event. Doubling the sample between looks
keeps the price small: to halve a width takes four times the trials anyway, and a look k costs
only a slightly smaller alpha (at 95 %: 0.025, 0.0083, 0.0042, ... at looks 0, 1, 2).

For a property with a `where:`, the count at look k is the trials among the first n_k that it
applies to; given those, its failures are binomial, so the bound holds as it is.
"""

from __future__ import annotations

from .intervals import clopper_pearson

FIRST = 256  # trials before the first look
RATIO = 2  # the sample doubles between looks


def schedule(cap: int, first: int = FIRST) -> list[int]:
    """The trial counts the estimate looks at: first, 2 first, 4 first, ..., the cap last."""
    looks, n = [], max(1, first)
    while n < cap:
        looks.append(n)
        n *= RATIO
    return looks + [cap]


def spent(confidence: float, look: int) -> float:
    """The confidence of look k's interval: 1 - alpha / ((k + 1)(k + 2))."""
    return 1.0 - (1.0 - confidence) / ((look + 1) * (look + 2))


class Sequence:
    """One property's confidence sequence over the looks: `update(k, failures, trials)` at look k
    (the looks in order), `interval` the running intersection."""

    def __init__(self, confidence: float):
        self.confidence = confidence
        self.interval = (0.0, 1.0)
        self.looks = 0

    def update(self, look: int, failures: int, trials: int) -> tuple[float, float]:
        lo, hi = clopper_pearson(failures, trials, spent(self.confidence, look))
        lo, hi = max(lo, self.interval[0]), min(hi, self.interval[1])
        if lo > hi:  # intervals of one sequence that do not meet: both cannot hold, keep the latest
            lo, hi = clopper_pearson(failures, trials, spent(self.confidence, look))
        self.interval, self.looks = (lo, hi), look + 1
        return self.interval

    @property
    def width(self) -> float:
        return self.interval[1] - self.interval[0]
