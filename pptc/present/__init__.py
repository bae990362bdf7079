"""Floor 6, what the book and the command line show: figures, tables and glue for the pages, the parameter and
sweep plots, the what-if widgets, and the environment report.

May import every floor below (core/, sim/, paper/, studies/, verdicts/); only pptc/__main__.py (the command
line) stands above it (tests/test_layers.py checks it).
"""
