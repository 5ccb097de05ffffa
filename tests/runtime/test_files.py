"""A file written beside its place and renamed over it: a write the disk refuses leaves the old
file whole (or none), and no part file."""

from __future__ import annotations

import errno
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from proactive_hri.runtime.files import replace_file, write_atomic


def _refused_after(data: bytes):
    def write(out):
        out.write(data)
        raise OSError(errno.ENOSPC, "No space left on device")
    return write


def test_a_refused_write_leaves_the_old_file_and_no_part(tmp_path):
    path = tmp_path / "report.md"
    path.write_text("the old report\n")
    with pytest.raises(OSError, match="No space left"):
        replace_file(path, _refused_after(b"half a new rep"))
    assert path.read_text() == "the old report\n" and sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]


def test_a_refused_first_write_leaves_nothing(tmp_path):
    with pytest.raises(OSError):
        replace_file(tmp_path / "new.csv", _refused_after(b"t,x\n0.0,"))
    assert list(tmp_path.iterdir()) == []


def test_through_a_symlink_the_target_is_replaced_and_the_link_kept(tmp_path):
    (tmp_path / "real.json").write_text("{}")
    (tmp_path / "link.json").symlink_to("real.json")
    write_atomic(tmp_path / "link.json", '{"new": 1}')
    assert (tmp_path / "link.json").is_symlink() and (tmp_path / "real.json").read_text() == '{"new": 1}'


def test_a_device_is_written_in_place():
    assert write_atomic("/dev/null", b"nothing kept") == Path("/dev/null")


def test_a_csv_the_disk_cuts_short_leaves_the_csv_before_it(tmp_path):
    """A file size limit (RLIMIT_FSIZE, SIGXFSZ ignored: EFBIG as on a full disk) under the trial's CSV."""
    (tmp_path / "trial.csv").write_text("the last trial's rows\n")
    script = textwrap.dedent("""
        import resource, signal, sys
        from proactive_hri.runtime.control.recorder import COLUMNS, Recorder
        rec = Recorder()
        rec.rows.extend((k * 0.002, *([0.5] * (len(COLUMNS) - 3)), -1, rec.state_id("s")) for k in range(5000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
        try:
            rec.write_csv(sys.argv[1])
        except OSError as exc:
            print(exc.errno)
    """)
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "trial.csv")], capture_output=True, text=True,
                          timeout=60)
    assert done.stdout.strip() == str(errno.EFBIG), done.stderr
    assert (tmp_path / "trial.csv").read_text() == "the last trial's rows\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trial.csv"]
