"""The sensors (encoder, filtered pressures) and the Kalman estimator of chapter 3."""
