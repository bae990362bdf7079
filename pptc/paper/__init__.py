"""Floor 3, the paper's cases and arguments: the scenarios of Figs. 1-12, feasibility, derivations, the
proof's analysis, the comparisons with [47] and [20], and the JSON/CSV records of the figures.

Imports core/ and sim/ only (tests/test_layers.py checks it).
"""
