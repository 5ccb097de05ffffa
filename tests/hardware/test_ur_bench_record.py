"""`proactive ur-bench` times what recording costs the adapter's 500 Hz loop: the figures exist
and are finite (their size is the bench's business, not a test's)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from .conftest import FREEZE_TOLERANT, _skip_reason

pytestmark = pytest.mark.hardware

HOST = "127.0.0.61"  # this file's own emulator address (tests/hardware/conftest.py)
KEYS = ("ur_record_python_work_unrecorded_median_us", "ur_record_python_work_recorded_median_us",
        "ur_record_python_work_difference_us", "ur_record_loop_cpu_unrecorded_median_us",
        "ur_record_loop_cpu_recorded_median_us", "ur_record_cost_per_cycle_us", "ur_record_cost_per_cycle_us_pairs_min",
        "ur_record_cost_per_cycle_us_pairs_max", "ur_record_readings_filled_after_us_per_period",
        "ur_record_mcap_written_after_us_per_period", "ur_record_mcap_bytes_per_period")


@pytest.fixture(scope="module")
def free_host():
    reason = _skip_reason(HOST)
    if reason:
        pytest.skip(reason)
    return HOST


def test_recorded_and_unrecorded_trials_give_finite_figures(free_host):
    from proactive_hri.runtime.bench.record import ur_record_figures

    figures = ur_record_figures(seconds=0.6, pairs=1, hosts=(free_host,))  # kept short: the tests' deadline
    for key in KEYS:
        assert isinstance(figures[key], float) and math.isfinite(figures[key]), key
    assert figures["ur_record_trials"] == 2
    assert figures["ur_record_cycles_unrecorded"] > 0 and figures["ur_record_cycles_recorded"] > 0
    assert sum(figures["ur_record_trial_endings"].values()) == 2


def test_ur_bench_prints_the_recording_figures(free_host, tmp_path):
    # The CLI, run from a folder outside the checkout, its emulator on this file's address.
    # Its silence checks as every whole-trial test here has them (conftest.FREEZE_TOLERANT): a loaded machine
    # freezes client and emulator together for longer than the real 20 ms watchdog.
    script = ("import sys; import proactive_hri.plant.ur.bench as bench; "
              f"bench.BENCH_HOSTS = ({free_host!r},); real = bench.load_hardware_config; "
              f"bench.load_hardware_config = lambda path, values: real(path, {{**values, **{FREEZE_TOLERANT!r}}}); "
              "from proactive_hri.runtime.cli.main import main; "
              "sys.exit(main(['ur-bench', '--seconds', '0.4', '--json']))")
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=20)
    assert done.returncode == 0, done.stderr
    figures = json.loads(done.stdout)
    assert "ur_python_work_median_us" in figures  # the loop's own figures, then the recording's
    for key in KEYS:
        assert math.isfinite(figures[key]), key
