"""The one exception type for bad user input: the command line prints its message and exits 2."""


class InputError(ValueError):
    """Invalid user input (a file, an argument, a parameter); the message says what and where."""
