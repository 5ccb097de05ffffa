"""`proactive study CONFIG --plant ur ...`: one subject's session of a study on the robot."""

from __future__ import annotations


def add_session_options(p) -> None:
    p.add_argument("--plant", choices=("sim", "ur"), help="ur: run one subject's session of the study on the robot")
    p.add_argument("--host", help="the UR's address (with --plant ur)")
    p.add_argument("--hardware", metavar="YAML", help="hardware config (default specs/hardware/ur10e.yaml)")
    p.add_argument("--subject", metavar="N", help="with --plant ur: the subject whose planned trials the session runs")
    p.add_argument("--participant", choices=("person", "emulated"), default="person",
                   help="person (default): the console shows each card to the participant; emulated: each card "
                        "goes to the emulator's twin over its control port, and the session runs unattended")
    p.add_argument("--yes", action="store_true", help="start each trial without waiting for a key")
    p.add_argument("--compare", metavar="SIMDIR", help="a simulated study's folder of the same plan: its figures "
                                                       "in a column beside this study's")


def on_the_robot(args, config) -> bool:
    plant = config.trial.get("plant") or {}
    return args.plant == "ur" or (args.plant is None and isinstance(plant, dict) and plant.get("kind") == "ur")


def run_session(args, config) -> int:
    from .errors import UserError

    raise UserError("--plant ur: robot sessions are not built yet")
