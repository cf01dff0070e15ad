"""The one exception type for bad user input: the command line prints its message and exits 2."""


class InputError(ValueError):
    """Invalid user input (a file, an argument, a parameter); the message says what and where.

    Example (a `ValueError`, so library callers may catch either):

    >>> issubclass(InputError, ValueError), str(InputError("plant.toml: no such file"))
    (True, 'plant.toml: no such file')
    """
