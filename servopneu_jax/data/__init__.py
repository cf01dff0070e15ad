"""Shipped data: the fitted valve characteristic and the tuned gains presets."""
