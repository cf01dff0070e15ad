"""The one exception type for bad user input (the command line prints its message and exits 2),
and the range of a seed."""


class InputError(ValueError):
    """Invalid user input (a file, an argument, a parameter); the message says what and where.

    Example (a `ValueError`, so library callers may catch either):

    >>> issubclass(InputError, ValueError), str(InputError("plant.toml: no such file"))
    (True, 'plant.toml: no such file')
    """


#: The largest noise or route seed: seeds are integers in 0..SEED_MAX, which `jax.random.key`
#: reads in a float32 process (int32 seeds) as in a float64 one.
SEED_MAX = 2**31 - 1


def check_seed(seed, where):
    """`seed` if it is an integer in 0..SEED_MAX, else an `InputError` naming `where`.

    Example:

    >>> check_seed(1000, "[validation] seed")
    1000
    >>> check_seed(2**40, "--seed")
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: --seed = 1099511627776 must be an integer in 0..2147483647
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= SEED_MAX:
        raise InputError(f"{where} = {seed!r} must be an integer in 0..{SEED_MAX}")
    return seed
