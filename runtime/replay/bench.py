"""What a replay costs, against running the trial: `python -m proactive_hri.runtime.replay.bench [--repeat N]`.

CPU time (process time), medians of N, of the shipped `soft_vs_soft_diff` trial: reading its
recording (every CRC checked, the channels decoded), the replay (its runtime built, every period
fed through it, compared with the recording), and running the trial itself, recorded.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.


def figures(repeat: int = 7) -> dict:
    from ..paths import specs_dir
    from ..recording.metadata import trial_record
    from ..trial import run_trial
    from .driver import run_replay
    from .recorded import read

    config = specs_dir() / "trials" / "soft_vs_soft_diff.yaml"
    times: dict = {"read_s": [], "replay_s": [], "run_s": []}
    with tempfile.TemporaryDirectory(prefix="proactive-replay-bench-") as scratch:
        path = Path(scratch) / "trial.mcap"
        result = run_trial(config)
        result.recorder.write(path, *trial_record(result))
        run_replay(read(path))  # warm: the chart compiled, the model loaded, as in any second replay
        for _ in range(repeat):
            t = time.process_time()
            recorded = read(path)
            times["read_s"].append(time.process_time() - t)
            t = time.process_time()
            run_replay(recorded)
            times["replay_s"].append(time.process_time() - t)
            t = time.process_time()
            run_trial(config)
            times["run_s"].append(time.process_time() - t)
    out = {name: round(statistics.median(v), 4) for name, v in times.items()}
    out.update(periods=len(recorded), repeat=repeat)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m proactive_hri.runtime.replay.bench", description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=7, help="repetitions (medians are reported; default 7)")
    args = p.parse_args(argv)
    if args.repeat < 1:
        p.error("--repeat: needs an integer >= 1")
    print(json.dumps(figures(args.repeat)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
