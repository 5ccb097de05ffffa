"""The config layer, on the ground floor: what every file a user hands proactive is read with.

    errors.py      the error root (ProactiveError; InputError, exit 2; RobotStopped, exit 1)
    source.py      the located YAML reader (every value knows its file, line and column)
    fields.py      field declarations: a config kind's keys, types and bounds, checked at their lines
    provenance.py  the `source:` forms a number or rule names its origin with
    wording.py     how a count reads in a message ("1 example", "2 examples")

statecharts/, runtime/ and plant/ import it; it imports nothing of theirs.
"""
