"""`proactive view RECORDING.mcap [--port P]`: a recording on the live page, with play, pause, seek
and speed (the page's own player); serves until Ctrl-C."""

from __future__ import annotations

import sys
import threading

from .errors import UserError

# Each handler imports its command's modules when it runs: a command loads only what it needs.

DEFAULT_PORT = 8765


def add_arguments(p) -> None:
    p.add_argument("recording", metavar="RECORDING", help="a trial's recording (proactive run --record FILE.mcap)")
    p.add_argument("--port", default=str(DEFAULT_PORT), help=f"the port to serve on (default {DEFAULT_PORT}; 0: any free one)")
    p.add_argument("--host", default="127.0.0.1", help="the address to serve on (default 127.0.0.1)")
    p.add_argument("--allow-remote", action="store_true", help="let --host be an address other than loopback")


def run(args) -> int:
    from ..live import LiveError, LiveView, RecordingSource
    from ..live.scene import scene_of_recording
    from ..recording import RecordingError, read_recording

    from .kinds import expect_recording

    expect_recording(args.recording, "view")
    if not args.port.isdigit() or int(args.port) > 65535:
        raise UserError(f"--port: expects a port from 0 to 65535, got {args.port!r}")
    try:
        recording = read_recording(args.recording)
        source = RecordingSource(recording)
    except RecordingError as exc:
        raise UserError(str(exc)) from None
    scene = scene_of_recording(recording)
    try:
        view = LiveView(args.host, int(args.port), allow_remote=args.allow_remote, flag="--host")
    except LiveError as exc:
        raise UserError(str(exc)) from None
    view.show(scene, source)
    print(f"viewing {args.recording} at {view.url} (Ctrl-C to stop)", flush=True)
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        print("proactive view: stopped", file=sys.stderr)
    finally:
        view.close()
    return 0
