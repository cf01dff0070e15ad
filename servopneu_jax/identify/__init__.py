"""Identification of friction, mass and valve parameters from recorded traces (issue 6)."""
