"""A recording played back as a `Plant`: period k's sample is the one the loop read in period k.

Open loop: the twists the loop commands go nowhere, so the pose, the twist and both wrenches are
the recorded ones whatever the chart decides. The recorded partner's log rides along as
`partner.events`, which is what the outcome's rules read of a partner.
"""

from __future__ import annotations

from types import SimpleNamespace

from proactive_hri.plant.protocol import Pose, Sample, Twist, Wrench

from .recorded import Recorded

_ZERO = (0.0, 0.0, 0.0)


class Playback:
    def __init__(self, recorded: Recorded, sensor_rate: float):
        n = len(recorded)
        rows = lambda a: a.tolist() if a is not None else [_ZERO] * n  # noqa: E731 - an absent stream reads zero
        t, stamps = recorded.t.tolist(), recorded.force_t.tolist()
        # Built once: the loop unpacks each sample as the tuple a plant gives it.
        self.samples = [Sample(t[k], Pose(*p), Twist(*v), Wrench(*r), Wrench(*h), stamps[k])
                        for k, (p, v, r, h) in enumerate(zip(rows(recorded.pose), rows(recorded.twist),
                                                             rows(recorded.robot_wrench), rows(recorded.human_wrench)))]
        self.sensor_rate = float(sensor_rate)
        self.partner = SimpleNamespace(events=list(recorded.partner_events))
        self.k = 0

    def reset(self, start=None) -> Sample:
        self.k = 0
        return self.samples[0]

    def read(self) -> Sample:
        return self.samples[min(self.k, len(self.samples) - 1)]  # after the last period: the last, held

    def command(self, twist) -> None:
        pass  # open loop: the recorded tray moved as it did

    def step(self, dt: float) -> None:
        self.k += 1

    def close(self) -> None:
        pass
