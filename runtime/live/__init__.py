"""The live view: a trial (or a recording) in a browser, as it happens.

`LiveView(host, port)` serves the page; `attach(config)` gives each trial's `Publisher`, the loop's
observer (ControlLoop.observer), which the loop never waits on; `RecordingSource` plays a recording.
Nothing below the command line imports this room.
"""

from .frames import FRAME_FIELDS, FRAME_RATE, Publisher
from .playback import RecordingSource
from .server import LiveError, LiveView, is_loopback, parse_address

__all__ = ["FRAME_FIELDS", "FRAME_RATE", "LiveError", "LiveView", "Publisher", "RecordingSource", "is_loopback",
           "parse_address"]
