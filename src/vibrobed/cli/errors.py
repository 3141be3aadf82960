"""The command line's error type, in a module of its own so every CLI module can import it."""

EXIT_USAGE = 2
EXIT_BLOWUP = 3


class UsageError(Exception):
    """Bad input: reported on one line, exit code 2."""
