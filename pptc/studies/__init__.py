"""Floor 4, many runs around the paper's: the one variant builder, the parameter studies (with the sensitivity plan),
sweeps and the sweep pages' specs,
and the semi-global reading of Theorem O1 (a search over designs).

Imports core/, sim/ and paper/ only (tests/test_layers.py checks it).
"""
