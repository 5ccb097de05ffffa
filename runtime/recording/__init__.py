"""A trial's recording: the channel list, the MCAP writer and reader (replay and export read it)."""

from .channels import CHANNELS, METADATA, PERIODIC, SPARSE, Channel
from .reader import Recording, RecordingError, read_recording
from .writer import write_recording

__all__ = ["CHANNELS", "METADATA", "PERIODIC", "SPARSE", "Channel", "Recording", "RecordingError",
           "read_recording", "write_recording"]
