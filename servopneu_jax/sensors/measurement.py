"""The measurement chain of section 2.7.2 and Table 2.9, sampled at 1 kHz.

- Position: a digital encoder with 5 um resolution (quantisation to the nearest count).
- Pressures: each chamber's absolute pressure plus white Gaussian noise of variance
  81957.9 Pa^2 (eq 2.124) per 1 kHz sample, then the first-order low-pass filter of eq 2.125,
  G_f(s) = 1 / (s / (2 pi f_c) + 1), f_c = 100 Hz.

The filter is discretised exactly for its zero-order-held input: the noisy sample taken at
t_k is held over [t_k, t_k+1), so y_k+1 = a y_k + (1 - a)(p_k + w_k) with a = exp(-2 pi f_c T).
The reading the controller gets at t_k is y_k (the filter's output then), one sample behind
the raw sample it has not yet integrated. The stationary variance of the filtered noise is
sigma^2 (1 - a) / (1 + a) (24 932 Pa^2, 158 Pa r.m.s., at the thesis values).

The encoder's rounding has a zero derivative almost everywhere, which would cut the feedback
path out of every closed-loop gradient. Its value is exact; its gradient is the identity
(a straight-through estimator) unless `straight_through=False`.
"""

import equinox as eqx
import jax
import jax.numpy as jnp

PRESSURE_NOISE_VARIANCE = 81957.9  # [Pa^2] eq 2.124
ENCODER_RESOLUTION = 5e-6  # [m] Table 2.9
PRESSURE_CUTOFF_HZ = 100.0  # [Hz] eq 2.125


class Sensors(eqx.Module):
    """The sensor models.

    **Fields:** `encoder_resolution` [m]; `pressure_noise_variance` [Pa^2] per sample;
    `pressure_cutoff_hz` [Hz] of the low-pass filter; `ideal` (static): exact position and
    pressures, no noise and no filter (for analysis); `straight_through` (static): identity
    gradient through the encoder's rounding.

    Example (Table 2.9's encoder and eq 2.124's noise):

    >>> sensors = Sensors()
    >>> float(sensors.encoder_resolution), float(sensors.pressure_noise_variance)
    (5e-06, 81957.9)
    """

    encoder_resolution: jnp.ndarray = ENCODER_RESOLUTION
    pressure_noise_variance: jnp.ndarray = PRESSURE_NOISE_VARIANCE
    pressure_cutoff_hz: jnp.ndarray = PRESSURE_CUTOFF_HZ
    ideal: bool = eqx.field(static=True, default=False)
    straight_through: bool = eqx.field(static=True, default=True)

    def filter_pole(self, sample_time):
        """a = exp(-2 pi f_c T): the exact discrete pole of eq 2.125.

        Example (100 Hz at 1 kHz):

        >>> round(float(Sensors().filter_pole(1e-3)), 4)
        0.5335
        """
        return jnp.exp(-2.0 * jnp.pi * self.pressure_cutoff_hz * sample_time)

    def encoder(self, x):
        """Encoder reading [m]: x rounded to the nearest count.

        Example: 12.3 um reads two counts; the gradient is the identity (straight through)
        unless switched off:

        >>> float(Sensors().encoder(12.3e-6))
        1e-05
        >>> float(jax.grad(Sensors().encoder)(12.3e-6))
        1.0
        >>> float(jax.grad(Sensors(straight_through=False).encoder)(12.3e-6))
        0.0
        """
        if self.ideal:
            return x
        q = self.encoder_resolution
        counted = q * jnp.round(x / q)
        if self.straight_through:
            return x + jax.lax.stop_gradient(counted - x)
        return counted

    def pressure_noise(self, key, shape=(2,)):
        """White pressure noise [Pa] for one sample of both chambers.

        Example (its spread over many samples is eq 2.124's 286 Pa):

        >>> noise = Sensors().pressure_noise(jax.random.key(0), (100_000,))
        >>> round(float(noise.std()), -1)
        290.0
        >>> Sensors(ideal=True).pressure_noise(jax.random.key(0)).tolist()
        [0.0, 0.0]
        """
        if self.ideal:
            return jnp.zeros(shape)
        return jnp.sqrt(self.pressure_noise_variance) * jax.random.normal(key, shape)

    def filter_step(self, filtered, raw, sample_time):
        """Filter state one sample later, the raw (noisy) sample held over the sample.

        Example: a 1-bar step moves the 100 Hz filter's output 1 - a = 47 % of the way in
        1 ms:

        >>> round(float(Sensors().filter_step(3e5, 4e5, 1e-3)))
        346651
        """
        a = self.filter_pole(sample_time)
        return a * filtered + (1.0 - a) * raw

    def pressure_reading(self, filtered, p_true):
        """What the controller reads: the filter's output, or the true pressure if ideal.

        Example:

        >>> Sensors().pressure_reading(3.1e5, 3e5), Sensors(ideal=True).pressure_reading(3.1e5, 3e5)
        (310000.0, 300000.0)
        """
        return p_true if self.ideal else filtered

    def filtered_noise_variance(self, sample_time):
        """Analytic stationary variance [Pa^2] of the filtered noise, sigma^2 (1 - a)/(1 + a).

        Example (158 Pa r.m.s. after the filter):

        >>> round(float(Sensors().filtered_noise_variance(1e-3)), 1)
        24932.9
        """
        a = self.filter_pole(sample_time)
        return self.pressure_noise_variance * (1.0 - a) / (1.0 + a)
