"""A hard human who stops and restarts: the rule, one law for one partner's floats and for arrays.

The paper (Hard Goal): when a human overpowers the robot "the robot will gradually slow down and
stop"; in the human-human experiments "humans either initiate a dialogue or use other nonverbal cues
such as body language, and restart the interaction". A trial here ends when the robot aborts, so a
restart can only show before the overpowering: with `restart_prob` per trial (only where a study
turns `restart:` on), a hard human in a standoff -- resisted for `restart_after`, the time easing
off as fast when not resisted, as a soft human's patience does -- lets go, waits `restart_pause`
with a relaxed hand, and leads to its own goal again, its push from zero. That the restart comes
before the abort, and its timing, are assumptions (specs/humans/population.yaml says why).
"""

from __future__ import annotations

from ..kernel import law


@law
def standoff(held, resisted, dt, restart_after, ops):
    """A hard human's time in a standoff after a look of `dt`: it grows while resisted and eases off
    as fast otherwise (never below 0); and whether it has lasted `restart_after`, time to stop."""
    grown, eased = held + dt, held - dt
    eased = ops.positive(eased)
    held = ops.where(resisted, grown, eased)
    return held, held >= restart_after
