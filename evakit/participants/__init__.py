"""Simulated participants and raters (for demos, tests and power analysis)."""
