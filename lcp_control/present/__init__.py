"""Presentation: figures (matplotlib) and the meshcat HTML page of a run."""
