"""Nonlinear solution of energy-based problems (SNES), continuation and stability."""
