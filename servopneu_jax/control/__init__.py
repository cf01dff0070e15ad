"""Controllers: pure init/step pairs with gains as pytrees (classical, two-valve, beyond the thesis)."""
