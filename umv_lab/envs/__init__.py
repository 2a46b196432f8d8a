"""Environments built from managers on top of the simulation layer."""
