"""The README's Replay section is true (its commands run as written from a folder outside the
checkout, its channel map loads, every flag it names exists), and --resimulate is labelled, starts
at the divergence and gives the same outcome for the same recording."""

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.cli.main import parser
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.replay.mapping import load_map

README = Path(__file__).resolve().parents[2] / "README.md"


def section() -> str:
    text = README.read_text()
    start = text.index("\n## Replay\n")
    return text[start:text.index("\n## ", start + 5)]


def test_the_section_comes_right_after_recordings():
    heads = re.findall(r"^## (.+)$", README.read_text(), flags=re.M)
    assert heads[heads.index("Recordings") + 1] == "Replay"


def test_every_flag_the_section_names_exists():
    named = set(re.findall(r"(?<![\w-])(--[a-z][a-z-]+)", section()))
    replay = parser(["replay"])._subparsers._group_actions[0].choices["replay"]
    flags = {s for a in replay._actions for s in a.option_strings}
    assert named - {"--record", "--seed"} <= flags, named - flags  # `proactive run`'s


def test_the_channel_map_of_the_section_loads(tmp_path):
    (block,) = re.findall(r"```yaml\n(.*?)```", section(), flags=re.S)
    (tmp_path / "lab.yaml").write_text(block)
    channel_map = load_map(tmp_path / "lab.yaml")
    assert set(channel_map.streams) == {"human_wrench", "robot_wrench", "pose", "twist"}


def test_the_sections_commands_run_as_written(tmp_path):
    (block,) = re.findall(r"```sh\n(.*?)```", section(), flags=re.S)
    outputs = []
    for line in block.splitlines():
        args = shlex.split(line.split("#")[0])
        if not args or any("<" in a or "my_soft" in a for a in args):
            continue  # a study folder of the reader's own
        assert args[0] == "proactive"
        args = [str(specs_dir() / a[len("specs/"):]) if a.startswith("specs/") else a for a in args[1:]]
        done = subprocess.run([sys.executable, "-m", "proactive_hri", *args], capture_output=True, text=True,
                              cwd=tmp_path, timeout=600)
        assert done.returncode == 0, done.stderr
        outputs.append(done.stdout)
    recorded, faithful, lowered, follower = outputs
    assert "faithful: " in faithful
    assert "diverged at period" in lowered and "counterfactual" in lowered
    assert json.loads(follower)["replay"]["divergence"] is not None
    assert (tmp_path / "replay.png").stat().st_size > 0


@pytest.fixture(scope="module")
def soft(tmp_path_factory):
    from proactive_hri.runtime.cli.main import main

    path = tmp_path_factory.mktemp("soft") / "soft.mcap"
    assert main(["run", str(specs_dir() / "trials" / "soft_vs_soft_diff.yaml"), "--record", str(path)]) == 0
    return path


def test_resimulate_goes_on_from_the_divergence_labelled_as_simulated(soft, cli):
    code, out, err = cli("replay", soft, "--overrides", "F_C=20", "--resimulate", "--json")
    assert code == 0, err
    found = json.loads(out)["replay"]
    simulated = found["resimulated"]
    assert simulated["simulated_from_s"] == found["divergence"]["t_s"]
    assert "simulated" in simulated["label"]
    cut = simulated["simulated_from_s"]
    replayed = json.loads(out)["transitions"]
    # up to the divergence the recording's; from it on closed loop: the same first decision there
    assert [t for t in simulated["transitions"] if t[0] < cut] == [t for t in replayed if t[0] < cut]
    assert [t for t in simulated["transitions"] if t[0] == cut] == [t for t in replayed if t[0] == cut]
    assert simulated["simulated_partner"]["goal"] in ("g1", "g2", "g3")
    again = json.loads(cli("replay", soft, "--overrides", "F_C=20", "--resimulate", "--json")[1])
    assert again["replay"]["resimulated"] == simulated  # seeded by the trial's seed: the same outcome


def test_resimulate_says_when_there_is_nothing_to_simulate(soft, cli):
    code, out, _ = cli("replay", soft, "--resimulate")
    assert code == 0
    assert "nothing to simulate" in out and "faithful" in out


def test_the_text_marks_what_is_simulated(soft, cli):
    code, out, err = cli("replay", soft, "--overrides", "F_C=20", "--resimulate")
    assert code == 0, err
    assert "SIMULATED" in out and "\n  ~ " in out


def test_the_bench_the_section_quotes_runs():
    from proactive_hri.runtime.replay.bench import figures

    out = figures(repeat=1)
    assert set(out) == {"read_s", "replay_s", "run_s", "periods", "repeat"} and out["periods"] > 1000
    assert "python -m proactive_hri.runtime.replay.bench" in section()
