"""Code hashes for the pipeline: the transitive import closure of a job's modules.

Each Snakemake rule records ``code_hash(entry modules)`` as a param; Snakemake
reruns a job when a param changes.  The closure is computed from the source (every
``import`` / ``from ... import`` statement, at module level or inside a function,
found with :mod:`ast`), not typed by hand, so a module a job imports cannot be left
out.  Only the project's own packages are followed (third-party code is pinned by
the environment, not by this hash).  A package's ``templates/`` folder (the HTML
templates and stylesheet of :mod:`afhsm.render.html`) is source of that package: its
files are hashed with the package's ``__init__``, so a template edit reruns exactly the
jobs whose code imports the package that renders it.

Standard library only: the Snakefile imports this before scheduling any job.
"""

from __future__ import annotations

import ast
import hashlib
import os
import sys
from collections.abc import Iterable, Mapping

__all__ = ["CodeTree"]


#: a package's folders that hold source which is not Python: hashed with the package
TEMPLATE_DIRS = ("templates",)
#: the nodes whose list fields can hold statements (see :meth:`CodeTree.import_statements`)
_HOLDS_STATEMENTS = (ast.stmt, ast.excepthandler, ast.match_case)


class CodeTree:
    """The project's packages on disk and the import graph between their modules.

    Parameters
    ----------
    roots : mapping of str to path
        Top-level package name -> its folder, e.g.
        ``{"afhsm": "src/afhsm", "paper_check": "paper_check"}``.  The first
        package is the default for names that do not start with a package root
        (``"render.figures"`` = ``afhsm.study.paper.figures``, ``"run"`` = ``afhsm.engine.run``).
    """

    def __init__(self, roots: Mapping[str, str | os.PathLike]):
        if not roots:
            raise ValueError("CodeTree needs at least one package root")
        self.roots = {name: os.fspath(path) for name, path in roots.items()}
        for name, path in self.roots.items():
            if not os.path.isfile(os.path.join(path, "__init__.py")):
                raise ValueError(f"package root {name!r}: no __init__.py in {path!r}")
        self.default = next(iter(self.roots))
        self._edges: dict[str, frozenset[str]] = {}
        self._foreign: dict[str, frozenset[str]] = {}
        self._files: dict[str, str | None] = {}
        self._statements: dict[str, tuple[ast.Import | ast.ImportFrom, ...]] = {}

    # ------------------------------------------------------------------ modules
    def module_file(self, name: str) -> str | None:
        """Source file of module ``name`` (dotted, absolute), or None if not ours."""
        if name not in self._files:  # looked up once: every import statement resolves each of its names
            self._files[name] = self._find(name)
        return self._files[name]

    def _find(self, name: str) -> str | None:
        top, *rest = name.split(".")
        if top not in self.roots:
            return None
        base = os.path.join(self.roots[top], *rest)
        for cand in (base + ".py", os.path.join(base, "__init__.py")):
            if os.path.isfile(cand):
                return cand
        return None

    def _is_package(self, name: str) -> bool:
        f = self.module_file(name)
        return f is not None and os.path.basename(f) == "__init__.py"

    def absolute(self, name: str) -> str:
        """``"render.figures"`` -> ``"afhsm.study.paper.figures"``; names under a package root unchanged."""
        if name.split(".")[0] in self.roots:
            return name
        return f"{self.default}.{name}"

    def _with_parents(self, name: str) -> list[str]:
        """``a.b.c`` -> ``[a, a.b, a.b.c]``: importing a submodule runs its packages' __init__."""
        parts = name.split(".")
        return [".".join(parts[:k]) for k in range(1, len(parts) + 1)]

    def _resolve(self, node: ast.AST, importer: str | None) -> list[str]:
        """Our modules named by one import statement (``importer`` for relative imports)."""
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if importer is None:
                    return []
                pkg = importer if self._is_package(importer) else importer.rpartition(".")[0]
                parts = pkg.split(".")
                if node.level - 1 >= len(parts):
                    raise ValueError(f"{importer}: relative import beyond the top-level package")
                base = ".".join(parts[: len(parts) - (node.level - 1)])
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            names = [target] + [f"{target}.{a.name}" for a in node.names if a.name != "*"]
        out = []
        for n in names:
            if self.module_file(n) is not None:
                out.extend(p for p in self._with_parents(n) if self.module_file(p) is not None)
        return out

    def import_statements(self, path: str | os.PathLike) -> tuple[ast.Import | ast.ImportFrom, ...]:
        """Every ``import`` and ``from ... import`` statement of one source file, at any depth
        (module level, in functions, classes, branches, ``try`` and ``match`` arms), in source
        order, read from the file at each call (:meth:`imports` and :meth:`foreign_imports` keep
        a module's, so each module of the tree is parsed once).

        Only statement lists are followed, never expressions: an import is a statement, and a
        statement lives only in the ``body``, ``orelse``, ``finalbody``, ``handlers`` and ``cases``
        lists of another statement (an expression cannot hold one; a lambda's body is an
        expression).  So this finds what :func:`ast.walk` over the whole tree finds, without
        visiting the expressions, which are most of a module's nodes (tests/test_codehash.py checks
        both ways agree on every module of the project)."""
        path = os.fspath(path)
        with open(path, "rb") as fh:
            todo = [ast.parse(fh.read(), filename=path)]
        found = []
        while todo:
            node = todo.pop()
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                found.append(node)
                continue
            inner = [v for _, value in ast.iter_fields(node) if isinstance(value, list) for v in value]
            todo.extend(v for v in reversed(inner) if isinstance(v, _HOLDS_STATEMENTS))  # popped in order
        return tuple(found)

    def _module_statements(self, name: str) -> tuple[ast.Import | ast.ImportFrom, ...]:
        """:meth:`import_statements` of module ``name``, parsed once for this tree."""
        if name not in self._statements:
            path = self.module_file(name)
            if path is None:
                raise ValueError(f"module {name!r} not found under {sorted(self.roots.values())}")
            self._statements[name] = self.import_statements(path)
        return self._statements[name]

    def imports(self, name: str) -> frozenset[str]:
        """Our modules imported anywhere in module ``name`` (one level, not transitive)."""
        if name not in self._edges:
            self._edges[name] = frozenset(
                m for node in self._module_statements(name) for m in self._resolve(node, name)
            )
        return self._edges[name]

    def foreign_imports(self, name: str) -> frozenset[str]:
        """Top-level names of the third-party packages module ``name`` imports (not ours, not
        the standard library), e.g. ``{"numpy", "numba"}``; relative imports are ours."""
        if name not in self._foreign:
            self._foreign[name] = self._foreign_in(self._module_statements(name))
        return self._foreign[name]

    def _foreign_in(self, statements: Iterable[ast.AST]) -> frozenset[str]:
        """Top-level third-party names of one file's import statements (see :meth:`foreign_imports`)."""
        tops = set()
        for node in statements:
            if isinstance(node, ast.Import):
                tops.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                tops.add(node.module.split(".")[0])
        return frozenset(
            t for t in tops if t not in self.roots and t not in sys.stdlib_module_names and t != "__future__"
        )

    def third_party(self, *entry_modules: str, prune: Iterable[str] = ()) -> list[str]:
        """Sorted top-level third-party packages imported anywhere in the closure (see :meth:`closure`)."""
        return sorted(set().union(*(self.foreign_imports(m) for m in self.closure(*entry_modules, prune=prune))))

    def script_imports(self, path: str | os.PathLike) -> list[str]:
        """Our modules a script (e.g. a percent-format notebook) imports, sorted."""
        return sorted({m for node in self.import_statements(path) for m in self._resolve(node, None)})

    def script_third_party(self, path: str | os.PathLike) -> list[str]:
        """Sorted top-level third-party packages a script (e.g. a percent-format notebook) imports:
        its own imports and those of the closure of our modules it imports (:meth:`third_party`)."""
        own = self._foreign_in(self.import_statements(path))
        ours = self.script_imports(path)
        return sorted(own.union(self.third_party(*ours) if ours else ()))

    def closure(self, *entry_modules: str, prune: Iterable[str] = ()) -> list[str]:
        """Sorted transitive import closure of ``entry_modules`` and their packages.

        ``prune``: modules (bare or dotted; a package prunes its submodules too) that
        are not followed, for modules imported only inside subcommands the caller
        does not run.  An entry module is never pruned.
        """
        if not entry_modules:
            raise ValueError("code hash of no module: name at least one entry module")
        cut = [self.absolute(p) for p in prune]

        def pruned(m: str) -> bool:
            return any(m == p or m.startswith(p + ".") for p in cut)

        todo = []
        for e in entry_modules:
            name = self.absolute(e)
            if self.module_file(name) is None:
                raise ValueError(f"entry module {e!r} ({name}) not found under {sorted(self.roots.values())}")
            todo.extend(self._with_parents(name))
        seen: set[str] = set()
        entries = set(todo)
        while todo:
            m = todo.pop()
            if m in seen or (pruned(m) and m not in entries):
                continue
            seen.add(m)
            todo.extend(self.imports(m) - seen)
        return sorted(seen)

    def templates(self, name: str) -> list[str]:
        """The files of package ``name``'s :data:`TEMPLATE_DIRS` (sorted paths; [] for a
        plain module or a package without one): source that is not Python."""
        if not self._is_package(name):
            return []
        base = os.path.dirname(self.module_file(name))
        out = []
        for sub in TEMPLATE_DIRS:
            for folder, dirs, files in os.walk(os.path.join(base, sub)):
                dirs[:] = sorted(d for d in dirs if d != "__pycache__")
                out += [os.path.join(folder, f) for f in files if not f.endswith((".pyc", ".tmp"))]
        return sorted(out)

    def hash(self, *entry_modules: str, prune: Iterable[str] = ()) -> str:
        """sha256 (16 hex digits) of the closure's module names and source bytes (a package's
        templates with it, each under its path relative to the package)."""
        h = hashlib.sha256()
        for m in self.closure(*entry_modules, prune=prune):
            path = self.module_file(m)
            with open(path, "rb") as fh:
                h.update(m.encode() + b"\0" + fh.read() + b"\0")
            for t in self.templates(m):
                with open(t, "rb") as fh:
                    rel = os.path.relpath(t, os.path.dirname(path)).replace(os.sep, "/")
                    h.update(f"{m}:{rel}".encode() + b"\0" + fh.read() + b"\0")
        return h.hexdigest()[:16]
