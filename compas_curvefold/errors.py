"""The one error type that user-facing entry points turn into ``error: ...`` and exit code 2."""


class InputError(ValueError):
    """Bad input from a user: a one-line message naming the problem and the fix.

    The CLI prints ``error: <message>`` on stderr and exits with code 2; nothing
    is written when it is raised.
    """
