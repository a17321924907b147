"""Simulation: sensing, the compiled closed loop, its results and their metrics."""
