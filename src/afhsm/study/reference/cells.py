"""Numbers compared as numbers: the relative difference of two cells, numbers inside texts and JSON included."""

from __future__ import annotations

import json
import math
import re

#: relative tolerance of NUMERIC (see the module docstring)
RTOL = 1e-6


def _num(a):
    if isinstance(a, bool):  # JSON's true and false are no numbers
        return None
    try:
        return float(a)
    except (TypeError, ValueError, OverflowError):
        return None


def _rel_num(x: float, y: float) -> float:
    """Relative difference of two numbers: 0 for equal ones and for NaN against NaN, inf for a
    non-finite value against another value, else ``|x - y| / max(|x|, |y|)``."""
    if x == y or (math.isnan(x) and math.isnan(y)):
        return 0.0
    if not (math.isfinite(x) and math.isfinite(y)):
        return math.inf
    return abs(x - y) / max(abs(x), abs(y))


def _rel(a, b) -> float | None:
    """Relative difference of two cells (inf against a non-finite mismatch); None when not numbers."""
    x, y = _num(a), _num(b)
    if x is None or y is None:
        return None
    return _rel_num(x, y)


#: a number inside a text: an optional sign, then digits with an optional fraction and
#: exponent (``1``, ``-0.5``, ``.5``, ``1.``, ``1.194321511660492``, ``6e-11``, ``+1E+05``), or
#: ``inf``, ``infinity``, ``nan`` in any case (Python's and JSON's spellings).  Not a number when
#: glued to a name or a number before it (``fig03``, ``s0.03_eta0.5``, ``gamma_x2``, the ``3`` of
#: ``1.2.3`` stay text), nor inf / nan inside a word (``information``, ``nano``).
_NUMBER = re.compile(
    r"(?<![A-Za-z0-9_.])[-+]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?|(?:inf(?:inity)?|nan)(?![A-Za-z0-9_]))",
    re.IGNORECASE,
)


def tokens(text: str) -> tuple[list[str], list[float]]:
    """The texts between the numbers of ``text`` (one more than the numbers) and the numbers
    (:data:`_NUMBER`): ``'{"eta": 0.5}'`` -> ``(['{"eta": ', '}'], [0.5])``.

    Examples
    --------
    >>> tokens('{"eta": 0.5, "gamma": [1e-3, -2]}')
    (['{"eta": ', ', "gamma": [', ', ', ']}'], [0.5, 0.001, -2.0])
    >>> tokens("fig03")  # digits glued to a name stay text
    (['fig03'], [])
    """
    texts, numbers, at = [], [], 0
    for m in _NUMBER.finditer(text):
        texts.append(text[at : m.start()])
        numbers.append(float(m.group()))
        at = m.end()
    texts.append(text[at:])
    return texts, numbers


def _text_rel(a: str, b: str) -> float | None:
    """The largest relative difference of the numbers of two texts, 0 when they hold none; None
    when their numbers differ in count or the text between them differs (no number comparison
    then: the texts differ)."""
    ta, na = tokens(a)
    tb, nb = tokens(b)
    if ta != tb:  # the same text between the numbers, hence the same count of numbers
        return None
    return max(map(_rel_num, na, nb), default=0.0)


def _json_rel(x, y) -> float | None:
    """The largest relative difference of the numbers of two parsed JSON values of the same shape
    (the same keys, list lengths, and texts as :func:`_text_rel` judges them); None otherwise."""
    if isinstance(x, bool) or isinstance(y, bool) or x is None or y is None:
        return 0.0 if (x is y or (type(x) is type(y) and x == y)) else None
    if isinstance(x, (int, float)) and isinstance(y, (int, float)):
        return _rel_num(float(x), float(y))
    if isinstance(x, str) and isinstance(y, str):
        return 0.0 if x == y else _text_rel(x, y)
    if isinstance(x, dict) and isinstance(y, dict):
        if set(x) != set(y):
            return None
        pairs = [(x[k], y[k]) for k in x]
    elif isinstance(x, list) and isinstance(y, list):
        if len(x) != len(y):
            return None
        pairs = list(zip(x, y, strict=True))
    else:
        return None
    worst = 0.0
    for u, v in pairs:
        d = _json_rel(u, v)
        if d is None:
            return None
        worst = max(worst, d)
    return worst


_NOT_JSON = object()


def _as_json(text: str):
    """``text`` parsed when it is a JSON object or array, else :data:`_NOT_JSON`."""
    t = text.strip()
    if not t.startswith(("{", "[")):
        return _NOT_JSON
    try:
        return json.loads(t)
    except ValueError:
        return _NOT_JSON


def cell_rel(a, b) -> float | None:
    """How far apart two cells are, as numbers: their relative difference when both are numbers
    (:func:`_rel`), else the largest relative difference of the numbers inside them, both parsed as
    JSON when both are a JSON object or array (:func:`_json_rel`), else both split by one
    tokenizer (:func:`tokens`, :func:`_text_rel`).  0 for identical cells and for texts without
    numbers that are equal; None when they differ otherwise than in their numbers (a text, a key,
    a count of numbers): such cells differ whatever the tolerance.

    Examples
    --------
    A fronts ``overrides`` cell whose gamma scale took another last bit (NumPy's AVX-512
    ``power`` against AVX2's) is far inside :data:`RTOL`; another rule name is no number:

    >>> a = '{"eta": 0.5, "gamma": [1.1943215116604917, 2.0]}'
    >>> b = '{"eta": 0.5, "gamma": [1.194321511660492, 2.0]}'
    >>> f"{cell_rel(a, b):.2e}", cell_rel(a, b) <= RTOL
    ('1.86e-16', True)
    >>> cell_rel("fair", "measured") is None, cell_rel("fig03", "fig04") is None
    (True, True)
    """
    d = _rel(a, b)
    if d is not None:
        return d
    if a is None or b is None or isinstance(a, bool) or isinstance(b, bool):
        return 0.0 if a == b else None
    if not isinstance(a, str) or not isinstance(b, str):
        return _json_rel(a, b)
    if a == b:
        return 0.0
    ja, jb = _as_json(a), _as_json(b)
    if ja is not _NOT_JSON and jb is not _NOT_JSON:
        return _json_rel(ja, jb)
    return _text_rel(a, b)


def _has_number(text) -> bool:
    return isinstance(text, str) and _NUMBER.search(text) is not None


def _json_num(d: float):
    return d if math.isfinite(d) else "inf"
