"""Matplotlib figures of the closed loop, sweeps, identification and the linear model."""
