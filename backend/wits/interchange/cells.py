"""Text cells of the CSV files wits writes, made inert for spreadsheets and read back unchanged.

A spreadsheet runs a cell that begins with ``=``, ``+``, ``-`` or ``@`` as a formula (and tab or
carriage return let one hide behind them): a hazard comment such as
``=HYPERLINK("http://evil.example/?d="&A2,"open")`` would send a colleague's data away when the
export is opened. OWASP's advice ("CSV Injection") is to put a single quote before such a cell,
which spreadsheets show as text. :func:`inert` does that, and :func:`restore` takes exactly one
quote off again, so wits' own import of its export gives back the original text. Quotes already
at the start of a formula-looking text are counted in (``'=x`` becomes ``''=x``): the rule is
one-to-one.
"""
from __future__ import annotations

import re

_FORMULA = re.compile(r"'*[=+\-@\t\r]")     # what inert() escapes: a trigger after any run of quotes
_ESCAPED = re.compile(r"'+[=+\-@\t\r]")     # what restore() unescapes: at least the one quote inert() added


def inert(text: str) -> str:
    """``text`` with a leading ``'`` when a spreadsheet would read it as a formula.

    Examples
    --------
    >>> inert('=HYPERLINK("http://evil.example/","open")')
    '\\'=HYPERLINK("http://evil.example/","open")'
    >>> inert("boulder field"), inert("-2 m step"), inert("'=x")
    ('boulder field', "'-2 m step", "''=x")
    """
    return "'" + text if _FORMULA.match(text) else text


def restore(text: str) -> str:
    """The original of a cell written by :func:`inert` (other text as it is).

    Examples
    --------
    >>> restore("'=1+1"), restore("''=x"), restore("'quoted'"), restore("rock")
    ('=1+1', "'=x", "'quoted'", 'rock')
    """
    return text[1:] if _ESCAPED.match(text) else text
