"""How the book prints a number: one formatter for every table, caption, sentence and message (issue 13).

Numbers are printed to 3 significant digits, without an exponent between 1e-3 and 1e5 (0.0959, 17.8, 1150,
17400) and with one outside (1.19e+06, 4.2e-05); ``inf``/``nan`` as Python prints them. A missing value
(``None``) prints as ``none`` by default: the tables' legend gives ``none`` as "the quantity does not exist"
(a run that never settles); a caller whose missing value means "not measurable" passes ``none="n/a"``.

A simulated number is known only to about the solver's tolerance; :func:`fmt_known` drops the digit that
another machine could print differently.

This module is pure text: it imports nothing of pptc and knows nothing of the book.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["fmt", "fmt_known", "fmt_array", "verdict_lead", "NOT_DECIDED"]


def fmt(v, digits: int = 3, none: str = "none") -> str:
    """``v`` to ``digits`` significant digits: 0.0959, 17.8, 1150, 17400, 1.19e+06, 1.2e+05, 0.00123, 4.2e-04.

    An exponent is used from 1e5 on and below 1e-3 (never for 0); ``none`` is printed for None; a bool
    prints as ``True``/``False``; ``inf``, ``-inf`` and ``nan`` as Python prints them.
    """
    if v is None:
        return none
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    v = float(v)
    if not math.isfinite(v):
        return str(v)
    x = float(f"{v:.{digits}g}")
    if x != 0 and (abs(x) >= 1e5 or abs(x) < 1e-3):
        mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
        if "." in mantissa:
            mantissa = mantissa.rstrip("0").rstrip(".")
        return f"{mantissa}e{exponent}"
    return f"{x:g}"


def fmt_known(v, digits: int = 3, rel: float = 1e-5, none: str = "none") -> str:
    """``v`` as :func:`fmt` prints it, with one digit fewer where the last one is not known.

    A simulated value is known to about the solver's tolerance (rtol 1e-6 by default); when moving it by
    ``rel`` (ten times that) either way changes its ``digits``-digit rounding, it sits on a rounding edge,
    and another machine prints the other neighbour (fig3-variant with its boundaries times 4: max |e_1|
    after T = 0.09605010 at the default tolerances, 0.09605003 at 1000x tighter, printed 0.096 on another
    machine). Such a value is printed to ``digits - 1`` digits (and so on, down to 1).
    """
    if v is None or isinstance(v, (bool, np.bool_)) or not math.isfinite(float(v)):
        return fmt(v, digits, none)
    v = float(v)
    while digits > 1 and fmt(v * (1 - rel), digits) != fmt(v * (1 + rel), digits):
        digits -= 1
    return fmt(v, digits)


def fmt_array(x, digits: int = 3, none: str = "none") -> str:
    """A vector as ``[a, b, ...]`` with each entry printed by :func:`fmt` (a state in a message)."""
    return "[" + ", ".join(fmt(e, digits, none) for e in np.asarray(x, dtype=float).ravel()) + "]"


# --------------------------------------------------------------------------- the verdict word
NOT_DECIDED = "Not decided"
"""The word of a verdict whose check decides nothing (``holds`` None), on every page."""


def verdict_lead(holds) -> str:
    """The word that opens a verdict sentence, from its ``holds``: True 'Holds', False 'Does not hold', None
    'Not decided'; the qualifiers 'partly' 'Holds in part', 'only ...', 'for ...', 'by construction ...'
    'Holds only ...' etc.; any other qualifier capitalised ('mixed': 'Mixed', 'holds, but ...': 'Holds, but ...')."""
    if holds is True:
        return "Holds"
    if holds is False:
        return "Does not hold"
    if holds is None:
        return NOT_DECIDED
    h = str(holds)
    if h == "partly":
        return "Holds in part"
    if h.startswith(("only", "for ", "by construction")):
        return f"Holds {h}"
    return h[:1].upper() + h[1:]
