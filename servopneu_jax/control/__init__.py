"""Controllers: pure init/step pairs, gains as pytrees (classical, two-valve, beyond the thesis)."""
