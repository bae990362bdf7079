"""Floor 2, running a law: the simulator, the metrics of a run, python-control interop, and drawing a result.

Imports core/ only (tests/test_layers.py checks it).
"""
