"""Checkpoints of an identification run: kill it, start it again, get the same result.

An identification is a fixed sequence of Levenberg-Marquardt solves (`shooting.py`: the free
fit, the refit with the unidentified parameters held, the held-parameter refits, the
held-out windows). The journal numbers the solves in the order they start and keeps, for
each, the solver's state after its latest step (`least_squares.levenberg_marquardt`'s
`on_step`): finished solves whole, the interrupted one where it stopped. A rerun replays the
finished solves from their saved solutions (one linearisation each) and continues the
interrupted one from its saved step, so it takes the same steps and ends at the same numbers
(`tests/test_identification.py` kills a fit and compares). The file is a pickle written
atomically after every step, keyed by a digest of everything the result depends on (the
trace's samples, the settings, the initial guess, the plant); another run's journal is
refused, not overwritten.
"""

import hashlib
import os
import pickle

import jax
import numpy as np

from servopneu_jax.io.atomic import atomic_write_bytes_via
from servopneu_jax.io.errors import InputError


def run_digest(*parts):
    """A short hash of the arrays, pytrees and plain values an identification depends on.

    Example (one sample changed, another digest):

    >>> a, b = np.zeros(3), np.array([0.0, 0.0, 1e-9])
    >>> len(run_digest(a, {"window": 0.5})), run_digest(a, "lugre") == run_digest(b, "lugre")
    (16, False)
    """
    digest = hashlib.sha256()
    for part in parts:
        leaves, treedef = jax.tree_util.tree_flatten(part)
        for leaf in leaves:
            if isinstance(leaf, (np.ndarray, jax.Array)):
                digest.update(np.ascontiguousarray(leaf).tobytes())
            else:
                digest.update(repr(leaf).encode())
        digest.update(str(treedef).encode())
    return digest.hexdigest()[:16]


class FitJournal:
    """The journal at `path` for the run with `digest` (module docstring). `solve_options()`
    gives the next solve's `resume` and `on_step` arguments; `remove()` deletes the file once
    the result is written.

    Example (a solve journalled step by step, then replayed from the file by a rerun: the
    same solution, no new steps):

    >>> import jax.numpy as jnp, pathlib, tempfile
    >>> from servopneu_jax.identify.least_squares import levenberg_marquardt
    >>> t = jnp.linspace(0.0, 1.0, 11)
    >>> def residuals(theta):
    ...     return theta[0] + theta[1] * t - (2.0 + 3.0 * t)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "fit.journal"
    >>> first = FitJournal(path, "run-1")
    >>> solved = levenberg_marquardt(residuals, np.zeros(2), **first.solve_options())
    >>> again = FitJournal(path, "run-1")
    >>> replayed = levenberg_marquardt(residuals, np.zeros(2), **again.solve_options())
    >>> again.resumed_solves, replayed.steps == solved.steps, replayed.theta.round(9).tolist()
    (1, True, [2.0, 3.0])
    >>> FitJournal(path, "run-2")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: ...fit.journal belongs to another identification ...
    """

    def __init__(self, path, digest):
        self.path, self.digest, self.states, self.next_solve = path, digest, [], 0
        if os.path.exists(path):
            try:
                with open(path, "rb") as stream:
                    saved = pickle.load(stream)
                found, states = saved["digest"], list(saved["states"])
            except (OSError, pickle.UnpicklingError, EOFError, KeyError, TypeError) as error:
                raise InputError(f"{path}: cannot read the identification checkpoint "
                                 f"({error}); delete it to start afresh") from None
            if found != digest:
                raise InputError(f"{path} belongs to another identification (other trace, "
                                 "settings, guess or plant); delete it or give another "
                                 "--checkpoint")
            self.states = states

    @property
    def resumed_solves(self):
        """How many solves the file held when it was opened (0: a fresh run)."""
        return len(self.states)

    def solve_options(self):
        """{'resume': saved state or None, 'on_step': callback} for the next solve.

        Example (a fresh journal has nothing to resume):

        >>> import pathlib, tempfile
        >>> journal = FitJournal(pathlib.Path(tempfile.mkdtemp()) / "fit.journal", "run-1")
        >>> options = journal.solve_options()
        >>> options["resume"], callable(options["on_step"]), journal.next_solve
        (None, True, 1)
        """
        index = self.next_solve
        self.next_solve += 1

        def on_step(state):
            state = dict(state, theta=np.asarray(state["theta"]))
            if index < len(self.states):
                self.states[index] = state
            else:
                self.states.append(state)
            payload = pickle.dumps({"digest": self.digest, "states": self.states})

            def write(temporary):
                with open(temporary, "wb") as stream:
                    stream.write(payload)

            atomic_write_bytes_via(self.path, write)

        return {"resume": self.states[index] if index < len(self.states) else None,
                "on_step": on_step}

    def remove(self):
        """Delete the checkpoint (the result it led to is written).

        Example:

        >>> import jax.numpy as jnp, pathlib, tempfile
        >>> from servopneu_jax.identify.least_squares import levenberg_marquardt
        >>> t = jnp.linspace(0.0, 1.0, 11)
        >>> def residuals(theta):
        ...     return theta[0] + theta[1] * t - (2.0 + 3.0 * t)
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "fit.journal"
        >>> journal = FitJournal(path, "run-1")
        >>> _ = levenberg_marquardt(residuals, np.zeros(2), **journal.solve_options())
        >>> exists_before = path.exists()
        >>> journal.remove()
        >>> exists_before, path.exists()
        (True, False)
        """
        if os.path.exists(self.path):
            os.remove(self.path)
