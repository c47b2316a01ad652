"""Counterbalancing designs, schedules and balance checks."""
