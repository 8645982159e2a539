"""Runnable examples (``python -m experiments.examples.<name>``)."""
