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
    `scales` (name -> the guess's magnitude), `linear` (names on a linear scale).

    Example (a Coulomb level [N] on the bounded log scale, a command offset [V] on a linear
    one, the mass held; theta = 0 is the guess):

    >>> names = ParameterMap(("alpha0", "u_off"), {"m": 4.0}, {"alpha0": 20.0, "u_off": 1.0},
    ...                      linear=("u_off",))
    >>> {name: float(value) for name, value in names.values(np.zeros(2)).items()}
    {'m': 4.0, 'alpha0': 20.0, 'u_off': 0.0}
    """

    def __init__(self, free, held, scales, linear=()):
        self.free, self.held, self.scales = tuple(free), dict(held), dict(scales)
        self.linear = tuple(linear)

    def with_free(self, free, held):
        """The same scales with another split into free and held.

        Example:

        >>> names = ParameterMap(("alpha0", "u_off"), {"m": 4.0}, {"alpha0": 20.0, "u_off": 1.0},
        ...                      linear=("u_off",))
        >>> only = names.with_free(("alpha0",), {"m": 4.0, "u_off": 0.0})
        >>> only.free, only.scales["alpha0"]
        (('alpha0',), 20.0)
        """
        return ParameterMap(free, held, self.scales, self.linear)

    def values(self, theta):
        """Physical values {name: value} of the unconstrained vector theta (bounded log map).

        Example (near the guess the log map is ln(value / scale): theta = ln 1.5 gives about
        1.5 times the guess; however large theta, at most LOG_RANGE times it):

        >>> names = ParameterMap(("alpha0", "u_off"), {"m": 4.0}, {"alpha0": 20.0, "u_off": 1.0},
        ...                      linear=("u_off",))
        >>> values = names.values(np.array([np.log(1.5), 0.2]))
        >>> round(float(values["alpha0"]), 2), float(values["u_off"])
        (29.99, 0.2)
        >>> float(names.values(np.array([1e6, 0.0]))["alpha0"]) <= 20.0 * LOG_RANGE
        True
        """
        bound = np.log(LOG_RANGE)
        values = {name: jnp.asarray(value, dtype=float) for name, value in self.held.items()}
        for i, name in enumerate(self.free):
            if name in self.linear:
                values[name] = self.scales[name] * theta[i]
            else:
                values[name] = self.scales[name] * jnp.exp(bound * jnp.tanh(theta[i] / bound))
        return values

    def theta(self, values):
        """The unconstrained vector theta of physical values {name: value} (inverse of `values`).

        Example (a round trip):

        >>> names = ParameterMap(("alpha0", "u_off"), {"m": 4.0}, {"alpha0": 20.0, "u_off": 1.0},
        ...                      linear=("u_off",))
        >>> theta = names.theta({"alpha0": 30.0, "u_off": 0.2})
        >>> {k: round(float(v), 9) for k, v in names.values(theta).items() if k != "m"}
        {'alpha0': 30.0, 'u_off': 0.2}
        """
        bound = np.log(LOG_RANGE)

        def one(name):
            if name in self.linear:
                return values[name] / self.scales[name]
            ratio = np.clip(np.log(values[name] / self.scales[name]) / bound, -0.999, 0.999)
            return bound * np.arctanh(ratio)

        return np.array([one(n) for n in self.free])

    def physical_stderr(self, values, theta_stderr):
        """First-order (delta-method) standard errors in physical units.

        Example (at the guess a log-scale error of 0.05 is 5 % of the value):

        >>> names = ParameterMap(("alpha0", "u_off"), {"m": 4.0}, {"alpha0": 20.0, "u_off": 1.0},
        ...                      linear=("u_off",))
        >>> names.physical_stderr({"alpha0": 20.0, "u_off": 0.2}, np.array([0.05, 0.01]))
        {'alpha0': 1.0, 'u_off': 0.01}
        """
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
    most `max_relative_stderr` and a positive parameter has not run to its range's edge.

    Example (5 % is within 10 %; a parameter 5000 times its guess ran to the edge):

    >>> identifiable, reasons = relative_stderr_verdicts(
    ...     {"a": 10.0, "b": 5000.0}, {"a": 0.5, "b": 1.0}, ("a", "b"), 0.1, {"a": 10.0, "b": 1.0})
    >>> identifiable, reasons["a"]
    ({'a': True, 'b': False}, 'relative standard error 5 % (within 10 %)')
    """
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
