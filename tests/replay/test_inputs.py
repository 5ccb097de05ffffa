"""Bad input to `proactive replay` is one line, exit 2, nothing written: a damaged or cut MCAP file, a
file that is not one, a recording without a channel the chart reads, a chart the recording cannot
feed, bad flags. And a lab's own ROS 2 bag, mapped, replays as our recording of the same trial does."""

import json
import shutil

import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from proactive_hri.runtime.paths import specs_dir

TRIAL = specs_dir() / "trials" / "hard_vs_soft_diff.yaml"


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    from proactive_hri.runtime.cli.main import main

    path = tmp_path_factory.mktemp("rec") / "trial.mcap"
    assert main(["run", str(TRIAL), "--record", str(path)]) == 0
    return path


def _one_line(code, out, err):
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _nothing_written(tmp_path, before):
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("damage", ["cut", "flipped", "empty", "text"])
def test_a_damaged_mcap_is_one_line(damage, recording, cli, tmp_path):
    data = recording.read_bytes()
    bad = tmp_path / "bad.mcap"
    if damage == "cut":
        bad.write_bytes(data[:len(data) * 2 // 3])
    elif damage == "flipped":
        middle = len(data) // 2
        bad.write_bytes(data[:middle] + bytes([data[middle] ^ 0xFF]) + data[middle + 1:])
    elif damage == "empty":
        bad.write_bytes(b"")
    else:
        bad.write_text("t,x,y\n0,0,0\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    line = _one_line(*cli("replay", "bad.mcap", "--plot", "out.png", "--json"))
    assert line.startswith("proactive replay: bad.mcap: ")
    _nothing_written(tmp_path, before)


def _without(recording, topic, path):
    """The recording copied with one channel left out (its metadata kept)."""
    with open(recording, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        with open(path, "wb") as out:
            writer = Writer(out)
            writer.start("ros2", "test")
            schemas, channels = {}, {}
            for sid, schema in summary.schemas.items():
                schemas[sid] = writer.register_schema(schema.name, schema.encoding, schema.data)
            for cid, channel in summary.channels.items():
                if channel.topic != topic:
                    channels[cid] = writer.register_channel(channel.topic, channel.message_encoding,
                                                            schemas[channel.schema_id])
            for record in reader.iter_metadata():
                writer.add_metadata(record.name, record.metadata)
            for _, channel, message in reader.iter_messages(log_time_order=False):
                if channel.id in channels:
                    writer.add_message(channels[channel.id], message.log_time, message.data, message.publish_time,
                                       message.sequence)
            writer.finish()
    return path


def test_a_recording_without_a_channel_the_chart_reads(recording, cli, tmp_path):
    _without(recording, "/wrench/robot/raw", tmp_path / "part.mcap")
    before = sorted(p.name for p in tmp_path.iterdir())
    line = _one_line(*cli("replay", "part.mcap", "--plot", "out.png"))
    assert "reads `stretch`" in line and "the robot-side wrench" in line and "hard.yaml:" in line
    _nothing_written(tmp_path, before)


def test_a_recording_without_the_human_wrench(recording, cli, tmp_path):
    _without(recording, "/wrench/human/raw", tmp_path / "part.mcap")
    line = _one_line(*cli("replay", "part.mcap"))
    assert "/wrench/human/raw" in line


@pytest.mark.parametrize("args, said", [
    (["--overrides", "F_abort"], "--overrides F_abort: expected PARAMETER=VALUE"),
    (["--overrides", "nope=3"], "--overrides nope=3:"),
    (["--overrides", "F_abort=abc"], "--overrides F_abort=abc:"),
    (["--behaviour", "no_such_chart"], "--behaviour no_such_chart: unknown behaviour"),
    (["--plot", "out.nope"], "--plot out.nope: unknown format"),
    (["--map", "x.yaml", "--behaviour", "hard"], "x.yaml: no such file"),
])
def test_bad_flags_are_one_line(args, said, recording, cli, tmp_path):
    shutil.copy(recording, tmp_path / "trial.mcap")
    before = sorted(p.name for p in tmp_path.iterdir())
    line = _one_line(*cli("replay", "trial.mcap", *args))
    assert said in line
    _nothing_written(tmp_path, before)


def test_no_such_recording(cli):
    assert "no such recording" in _one_line(*cli("replay", "missing.mcap"))


# ---- a lab's own bag, through a channel map


def test_a_mapped_bag_replays_as_our_recording_of_the_same_trial(recording, cli, tmp_path, bag):
    bag.write(recording, tmp_path / "lab.mcap")
    (tmp_path / "lab.yaml").write_text(bag.map_text(recording))
    code, out, err = cli("replay", "lab.mcap", "--map", "lab.yaml", "--behaviour", "hard", "--json")
    assert code == 0, err
    theirs = json.loads(out)
    code, out, err = cli("replay", recording, "--json")
    ours = json.loads(out)
    assert theirs["transitions"] == ours["transitions"]
    assert theirs["outcome"] == ours["outcome"] and theirs["goal_reached"] == ours["goal_reached"]


def test_a_stream_the_map_leaves_out_refuses_a_chart_that_reads_it(recording, cli, tmp_path, bag):
    bag.write(recording, tmp_path / "lab.mcap", leave_out=("robot_wrench",))
    (tmp_path / "lab.yaml").write_text(bag.map_text(recording, leave_out=("robot_wrench",)))
    line = _one_line(*cli("replay", "lab.mcap", "--map", "lab.yaml", "--behaviour", "hard"))
    assert "reads `stretch`" in line


def test_a_topic_the_file_lacks_is_one_line_at_its_map_line(recording, cli, tmp_path, bag):
    bag.write(recording, tmp_path / "lab.mcap", leave_out=("twist",))
    (tmp_path / "lab.yaml").write_text(bag.map_text(recording))
    line = _one_line(*cli("replay", "lab.mcap", "--map", "lab.yaml", "--behaviour", "hard"))
    assert "lab.yaml:" in line and "/lab/tray_twist is not a channel of lab.mcap" in line


@pytest.mark.parametrize("edit, said", [
    (lambda t: t.replace("channel_map: lab\n", ""), "channel_map"),
    (lambda t: t.replace("sensor_rate: 200", "sensor_rate: -1"), "sensor_rate"),
    (lambda t: t.replace("time: header", "time: wall"), "one of header, log"),
    (lambda t: t.replace("streams:", "stream:"), "stream"),
    (lambda t: t.replace("/lab/tray_pose", "[1, 2]"), "streams.pose.topic"),
])
def test_a_bad_map_is_one_line_at_its_line(edit, said, recording, cli, tmp_path, bag):
    bag.write(recording, tmp_path / "lab.mcap")
    (tmp_path / "lab.yaml").write_text(edit(bag.map_text(recording)))
    code, out, err = cli("replay", "lab.mcap", "--map", "lab.yaml", "--behaviour", "hard")
    assert code == 2 and out == "" and "Traceback" not in err
    lines = err.strip().splitlines()  # one line per problem, each at its line
    assert all(line.startswith("proactive replay: lab.yaml:") for line in lines)
    assert any(said in line for line in lines)


def test_a_map_needs_a_chart(recording, cli, tmp_path, bag):
    bag.write(recording, tmp_path / "lab.mcap")
    (tmp_path / "lab.yaml").write_text(bag.map_text(recording))
    assert "--behaviour CHART" in _one_line(*cli("replay", "lab.mcap", "--map", "lab.yaml"))


def test_a_chart_that_needs_a_robot_goal_the_trial_had_not(cli, tmp_path):
    assert cli("run", specs_dir() / "trials" / "follower_vs_soft.yaml", "--record", "f.mcap")[0] == 0
    line = _one_line(*cli("replay", "f.mcap", "--behaviour", "hard"))
    assert "--overrides robot_goal=g1" in line
    assert "--overrides robot_goal=g9: needs a goal of the trial's layout" in _one_line(
        *cli("replay", "f.mcap", "--behaviour", "hard", "--overrides", "robot_goal=g9"))
    code, out, err = cli("replay", "f.mcap", "--behaviour", "hard", "--overrides", "robot_goal=g1", "--json")
    assert code == 0, err
    assert json.loads(out)["robot_goal"] == "g1"  # judged against it, as a trial's robot_goal
