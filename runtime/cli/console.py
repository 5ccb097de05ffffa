"""The experimenter's console of a robot session: a plain terminal screen (works under tmux and over
ssh), one card per trial, one key per decision.

Before each trial it shows the participant's instruction card -- the goal and the commitment, as the
paper's participants were given them -- and, apart, the robot's role for the experimenter, then
waits for a key: `s` start, `r` repeat the last trial, `k` skip this one, `i` mark the last trial
invalid, `d` done after the subject's last trial, `q` quit (repeat, skip and invalid ask for a reason). Keys are read as lines from standard
input, so a script can drive it; the end of input is a quit. With `yes`, every trial starts at once.
"""

from __future__ import annotations

import sys

from ..study.session import Choice

KEYS = {"s": "start", "r": "repeat", "k": "skip", "i": "invalid", "d": "done", "q": "quit"}
LABELS = {"start": "[s]tart", "repeat": "[r]epeat the last trial", "skip": "s[k]ip this one",
          "invalid": "[i]nvalid: the last trial does not count", "done": "[d]one: the last trial counts, end",
          "quit": "[q]uit"}
COMMITMENTS = {  # what the card tells the participant
    "hard": "HARD: take the tray to your goal, whatever the robot does",
    "soft": "SOFT: lead to your goal, but give in if the robot insists on another",
    "none": "NO GOAL: let the robot lead",
}


class TerminalConsole:
    def __init__(self, yes: bool = False, goal_angles: dict | None = None, stdin=None, stdout=None):
        self.yes = yes
        self.angles = goal_angles or {}  # goal name -> its direction, degrees, for the card
        self.stdin, self._stdout = stdin, stdout

    @property
    def stdout(self):  # sys.stdout as it is now: the UR's output diversion replaces it once the session starts
        return self._stdout or sys.stdout

    def _readline(self) -> str:
        return (self.stdin or sys.stdin).readline()

    def _print(self, text: str = "") -> None:
        self.stdout.write(text + "\n")
        self.stdout.flush()

    def card(self, card: dict) -> None:
        if self.stdout.isatty() and not self.yes:
            self.stdout.write("\033[2J\033[H")  # a fresh screen per card
        kind = "PRACTICE" if card["practice"] else "TRIAL"
        goal = card["goal"]
        where = f"{goal} ({self.angles[goal]:+g} deg)" if goal in self.angles else (goal or "none")
        attempt = f", attempt {card['attempt']}" if card["attempt"] > 1 else ""
        robot = card["robot_role"] + (f", its goal {card['robot_goal']}" if card["robot_goal"] else ", no goal of its own")
        self._print(f"==== {kind} {card['trial']} ({card['of']}{attempt}) -- subject {card['subject']} ====")
        self._print("  for the participant:")
        self._print(f"    goal:        {where}")
        self._print(f"    commitment:  {COMMITMENTS.get(card['commitment'], card['commitment'])}")
        self._print(f"  for the experimenter: robot {robot}")

    def choose(self, allowed: tuple[str, ...]) -> Choice:
        if self.yes:
            return Choice(next(k for k in ("start", "done", "quit") if k in allowed))
        keys = {k: name for k, name in KEYS.items() if name in allowed}
        prompt = "  " + "  ".join(LABELS[name] for name in keys.values()) + "\n  > "
        while True:
            key = self._ask(prompt)
            if key is None:
                return Choice("quit")
            name = keys.get(key.strip().lower()[:1])
            if name is None:
                self._print(f"  not a key here: {key.strip()!r}")
                continue
            if name not in ("repeat", "skip", "invalid"):
                return Choice(name)
            reason = self._ask("  reason (one line): ")
            if reason is None:
                return Choice("quit")
            if reason.strip():
                return Choice(name, reason.strip())
            self._print(f"  {name} needs a reason")

    def _ask(self, prompt: str) -> str | None:
        self.stdout.write(prompt)
        self.stdout.flush()
        line = self._readline()
        return line.rstrip("\n") if line else None

    def tell(self, line: str) -> None:
        self._print(f"  {line}")
