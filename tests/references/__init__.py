"""Slow, obviously correct reference implementations that the kernels are tested against."""
