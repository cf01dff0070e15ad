"""Gain auto-tuning: configuration, relaxed objective, Adam loop, random search, held-out checks."""
