"""The one kind of error every command prints as a line of its own: what the user asked for is wrong."""

from proactive_hri.config.errors import InputError

EXIT_USER_ERROR = 2
EXIT_ROBOT_STOPPED = 1


class UserError(InputError):
    """A mistake in what the user asked for; printed as one line, exit 2."""
