"""Parameters of an identification: the map between physical values and the solver's vector.

A positive parameter is value = scale exp(B tanh(theta / B)), B = ln(LOG_RANGE): a log
parametrisation near the guess (theta = ln(value / scale)) that keeps the value within a
factor LOG_RANGE of it, so that a parameter the data do not constrain cannot run off to 0 or
infinity (and make the model non-finite) before the verdict catches it (`at_range_edge`). A
parameter named in `linear` (an offset, a voltage) is value = scale theta.
"""

import jax.numpy as jnp
import numpy as np

#: positive parameters stay within this factor of their initial guess (either way)
LOG_RANGE = 1e3


class ParameterMap:
    """theta <-> physical values: `free` names from theta, every other name held at `held`;
    `scales` (name -> the guess's magnitude), `linear` (names on a linear scale)."""

    def __init__(self, free, held, scales, linear=()):
        self.free, self.held, self.scales = tuple(free), dict(held), dict(scales)
        self.linear = tuple(linear)

    def with_free(self, free, held):
        """The same scales with another split into free and held."""
        return ParameterMap(free, held, self.scales, self.linear)

    def values(self, theta):
        """Physical values {name: value} of the unconstrained vector theta (bounded log map)."""
        bound = np.log(LOG_RANGE)
        values = {name: jnp.asarray(value, dtype=float) for name, value in self.held.items()}
        for i, name in enumerate(self.free):
            if name in self.linear:
                values[name] = self.scales[name] * theta[i]
            else:
                values[name] = self.scales[name] * jnp.exp(bound * jnp.tanh(theta[i] / bound))
        return values

    def theta(self, values):
        """The unconstrained vector theta of physical values {name: value} (inverse of `values`)."""
        bound = np.log(LOG_RANGE)

        def one(name):
            if name in self.linear:
                return values[name] / self.scales[name]
            ratio = np.clip(np.log(values[name] / self.scales[name]) / bound, -0.999, 0.999)
            return bound * np.arctanh(ratio)

        return np.array([one(n) for n in self.free])

    def physical_stderr(self, values, theta_stderr):
        """First-order (delta-method) standard errors in physical units."""
        bound, stderr = np.log(LOG_RANGE), {}
        for name, s, t in zip(self.free, theta_stderr, self.theta(values)):
            if name in self.linear:
                stderr[name] = float(self.scales[name] * s)
            else:
                slope = 1.0 - np.tanh(t / bound) ** 2  # d ln(value) / d theta
                stderr[name] = float(abs(values[name]) * slope * s)
        return stderr


def at_range_edge(value, scale):
    """True when a positive parameter sits at the edge of its range (99 % of the way).

    Example (a positive parameter may move a factor LOG_RANGE = 1000 from its initial guess):

    >>> bool(at_range_edge(2.0, 1.0)), bool(at_range_edge(1000.0, 1.0))
    (False, True)
    """
    return abs(np.log(value / scale)) > 0.99 * np.log(LOG_RANGE)


def relative_stderr_verdicts(values, stderr, free, max_relative_stderr, scales, linear=()):
    """identifiable (bool) and a reason per free parameter: the relative standard error is at
    most `max_relative_stderr` and a positive parameter has not run to its range's edge."""
    identifiable, reasons = {}, {}
    for name in free:
        relative = stderr[name] / abs(values[name]) if values[name] != 0 else np.inf
        ok = bool(np.isfinite(relative) and relative <= max_relative_stderr)
        reason = (f"relative standard error {100 * relative:.3g} % "
                  f"({'within' if ok else 'above'} {100 * max_relative_stderr:g} %)")
        if name not in linear and at_range_edge(values[name], scales[name]):
            ok = False
            reason = (f"it ran to the edge of its range (a factor {LOG_RANGE:g} from the "
                      "initial guess): the data do not constrain it")
        identifiable[name], reasons[name] = ok, reason
    return identifiable, reasons
