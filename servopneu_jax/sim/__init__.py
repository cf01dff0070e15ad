"""Time stepping: the fixed-step integrator, the open and the closed loop."""
