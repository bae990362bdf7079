"""Floor 1, the paper's equations: functions (kappa, the stretch, the mapping, Psi), the fuzzy basis,
constraints, systems, the PPTC law (controller), the comparison laws (baselines/) and the notation.

Imports nothing of pptc outside core/ (tests/test_layers.py checks it).
"""
