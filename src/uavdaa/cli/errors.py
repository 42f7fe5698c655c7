"""The error type of the command line."""


class UserError(Exception):
    """An error in what the user asked for: one line on stderr, exit code 2."""
