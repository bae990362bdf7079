"""Floor 5, the claims registry: every claim of the paper with the check that decides it, reading every floor below.

Imports core/, sim/, paper/ and studies/ only (tests/test_layers.py checks it).
"""
