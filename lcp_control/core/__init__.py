"""The foundation: errors, units, numbers in text, files, the time grid, linear algebra, typed
data trees and their TOML form. Imports nothing of the toolkit above it."""
