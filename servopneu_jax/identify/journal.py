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
    """A short hash of the arrays, pytrees and plain values an identification depends on."""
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
    the result is written."""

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
        """{'resume': saved state or None, 'on_step': callback} for the next solve."""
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
        """Delete the checkpoint (the result it led to is written)."""
        if os.path.exists(self.path):
            os.remove(self.path)
