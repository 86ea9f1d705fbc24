"""The one YAML loader of the project: PyYAML's safe loader, strict.

Every YAML file the project reads (the configuration and its variants, the schema,
``config/assumptions.yaml``, paper_check's claims and their schema) goes through
:func:`load_yaml`; a test keeps ``yaml.safe_load`` and ``yaml.load`` out of the rest of
the source tree.  On top of :class:`yaml.SafeLoader` it refuses

- a key given twice in one mapping, wherever it stands (block or flow style, on one
  line or on two): PyYAML and Snakemake keep the last silently.  The keys of one
  mapping node are compared as the values they construct to (``1`` and ``0x1`` are the
  same key), whatever their lines.  A merge key (``<<: *base``) is no duplicate of the
  keys it brings in: a key written in the mapping overrides a merged one, as YAML says;
  ``<<`` written twice in one mapping is refused like any other key (merge a list,
  ``<<: [*a, *b]``);
- a document that holds more than :data:`MAX_NODES` values with its aliases expanded
  (an "alias bomb": nine levels of nine aliases, 600 bytes, expand to 4e8 values).  The
  count is kept while the document is composed, before anything is constructed: each
  alias counts the values of the node it names, so the bomb is refused at the alias
  that crosses the limit, in time and memory linear in the file's size.  An alias to a
  node that contains it (an endless document) is refused too.

Every refusal is a :class:`StrictYAMLError` (a ``ValueError``) whose message names the
file, the line and the column.  The constructed values are exactly those of
``yaml.safe_load``.
"""

from __future__ import annotations

import os
import reprlib
from typing import Any

import yaml

__all__ = ["MAX_NODES", "StrictYAMLError", "load_yaml"]

#: most values (mappings, lists, keys and scalars, aliases expanded) a YAML file may hold: the
#: default configuration has about 400, the claims file about 1400, so this leaves room for any
#: hand-written file while refusing an alias bomb before anything walks it
MAX_NODES = 100_000
#: longest quotation of a key in a message
_KEY_CHARS = 200

_MERGE = "tag:yaml.org,2002:merge"
_VALUE = "tag:yaml.org,2002:value"  # a plain ``=``: the safe constructor reads it as the string "="


class StrictYAMLError(ValueError):
    """A YAML file refused by :func:`load_yaml`.

    Attributes
    ----------
    path : str
        The file, as given.
    line : int or None
        The line (1-based) at fault, when known.
    reason : str
        What is wrong, with the line and column, without the file:
        ``"not valid YAML: line 3, column 12: key 'rate_hz' given twice (first on line 3, column 3)"``
        or ``"line 9, column 5: more than 100000 values ..."``.  ``str(error)`` is
        ``"<path>: <reason>"``.
    """

    def __init__(self, path: str, reason: str, line: int | None = None):
        super().__init__(f"{path}: {reason}")
        self.path, self.reason, self.line = path, reason, line


class _TooBig(yaml.composer.ComposerError):
    """Past the node limit (a composer error, so that PyYAML's marks come with it)."""


def _short(value) -> str:
    r = reprlib.Repr()  # keyword arguments only from Python 3.12
    r.maxstring = r.maxother = _KEY_CHARS
    r.maxlevel, r.maxdict, r.maxlist = 2, 4, 4
    text = r.repr(value)
    return text if len(text) <= _KEY_CHARS else text[: _KEY_CHARS - 3] + "..."


def _at(mark) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}"


class _Loader(yaml.SafeLoader):
    """:class:`yaml.SafeLoader` that counts the expanded values while composing and refuses a
    key given twice in one mapping node."""

    def __init__(self, stream, max_nodes: int):
        super().__init__(stream)
        self._max_nodes = max_nodes
        self._total = 0  # values so far, each alias counted as the values of the node it names
        self._sizes: dict[int, int] = {}  # id(node) -> its values, aliases expanded (complete nodes)

    def compose_node(self, parent, index):
        if self.check_event(yaml.events.AliasEvent):
            event = self.peek_event()
            node = super().compose_node(parent, index)  # the anchored node itself (or undefined alias)
            size = self._sizes.get(id(node))
            if size is None:  # the anchored node is still being composed: it contains its alias
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    f"alias *{event.anchor} stands inside the node it names (an endless document)",
                    event.start_mark,
                )
            self._add(size, event.start_mark)
            return node
        node = super().compose_node(parent, index)  # children come through here first
        if isinstance(node, yaml.MappingNode):
            size = 1 + sum(self._sizes[id(k)] + self._sizes[id(v)] for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            size = 1 + sum(self._sizes[id(v)] for v in node.value)
        else:
            size = 1
        self._sizes[id(node)] = size
        self._add(1, node.start_mark)
        return node

    def _add(self, n: int, mark) -> None:
        self._total += n
        if self._total > self._max_nodes:
            raise _TooBig(
                None,
                None,
                f"more than {self._max_nodes} values (the limit MAX_NODES of afhsm.plumbing.strict_yaml; "
                "YAML aliases expanded): refused before it is built",
                mark,
            )

    def compose_mapping_node(self, anchor):
        node = super().compose_mapping_node(anchor)
        seen: dict = {}
        for key_node, _ in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                continue  # a list or mapping as a key: the constructor refuses it (unhashable)
            if key_node.tag == _MERGE:
                key = (_MERGE, None)
            elif key_node.tag == _VALUE:
                key = key_node.value
            else:
                key = self.construct_object(key_node, deep=True)
            try:
                first = seen.setdefault(key, key_node.start_mark)
            except TypeError:
                continue
            if first is not key_node.start_mark:
                where = f"line {first.line + 1}" if first.line != key_node.start_mark.line else _at(first)
                name = "<<" if key == (_MERGE, None) else _short(key)
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {name} given twice (first on {where})", key_node.start_mark
                )
        return node


def _reason(exc: yaml.YAMLError) -> tuple[str, int | None]:
    """``exc`` as one line, with the line and column, without the file name; and the line."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if not isinstance(exc, yaml.MarkedYAMLError) or mark is None:
        return f"not valid YAML: {' '.join(str(exc).split())}", None
    problem, context = exc.problem, exc.context
    text = (problem or context or type(exc).__name__).removeprefix("but ")
    if problem and context:
        at = f" at {_at(exc.context_mark)}" if exc.context_mark is not None and exc.context_mark is not mark else ""
        text += f" ({context}{at})"
    text = f"{_at(mark)}: {text}"
    if not isinstance(exc, _TooBig):
        text = f"not valid YAML: {text}"
    return " ".join(text.split()), mark.line + 1


def load_yaml(path: str | os.PathLike, *, max_nodes: int = MAX_NODES) -> Any:
    """Read the one YAML document of file ``path``, strictly.

    Parameters
    ----------
    path : str or os.PathLike
        The file (UTF-8).
    max_nodes : int, optional
        Most values the document may hold with its aliases expanded (default :data:`MAX_NODES`).

    Returns
    -------
    object
        What ``yaml.safe_load`` returns for the file (``None`` for an empty one).

    Raises
    ------
    StrictYAMLError
        The file is not YAML, holds a key twice in one mapping, more than ``max_nodes``
        values, an alias inside the node it names, or more than one document; the message
        names the file, the line and the column.
    OSError
        The file cannot be read (it names the file).
    """
    name = os.fspath(path)
    with open(path, encoding="utf-8") as fh:
        loader = None
        try:
            loader = _Loader(fh, max_nodes)  # reads the first bytes
            return loader.get_single_data()
        except yaml.YAMLError as exc:
            reason, line = _reason(exc)
            raise StrictYAMLError(name, reason, line) from None
        except UnicodeDecodeError as exc:
            raise StrictYAMLError(name, f"not UTF-8 text: {exc}") from None
        except RecursionError:
            mark = loader.get_mark()
            raise StrictYAMLError(name, f"not valid YAML: {_at(mark)}: nested too deeply", mark.line + 1) from None
        finally:
            if loader is not None:
                loader.dispose()
