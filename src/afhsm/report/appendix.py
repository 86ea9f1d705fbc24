"""The report's closing sections: the assumptions, the errata with their numeric evidence, the
executed notebooks (offline) and the provenance."""

from __future__ import annotations

import json
import platform
import re
import subprocess
from importlib import metadata
from pathlib import Path

from ..config import config_hash
from ..plumbing.strict_yaml import load_yaml


def _value(cfg: dict, key: str):
    node = cfg
    for part in key.split("."):
        node = node[part]
    return node


def _short(v) -> str:
    s = json.dumps(v)
    return s if len(s) <= 90 else s[:87] + "..."


def assumptions_section(cfg: dict, path: Path) -> list[dict]:
    entries = load_yaml(path)
    rows = []
    for e in entries:
        try:
            val = _value(cfg, e["key"])
        except KeyError:
            continue
        rows.append(
            {
                "key": e["key"],
                "value": _short(val),
                "source": e["source"],
                "ref": e.get("ref", ""),
                "reason": e.get("reason", ""),
            }
        )
    return rows


def _flatten(obj, prefix=""):
    """Nested evidence as (dotted key, value) pairs, for a readable table."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(obj, list) and obj and all(isinstance(x, (int, float)) for x in obj):
        yield prefix, ", ".join(f"{x:.4g}" if isinstance(x, float) else str(x) for x in obj)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _flatten(v, f"{prefix}[{i}]")
    else:
        yield prefix, (f"{obj:.4g}" if isinstance(obj, float) else str(obj))


def errata_section(errata: list) -> list[dict]:
    return [
        {
            "equation": e["equation"],
            "id": e["id"],
            "printed": e["printed"],
            "used": e["used"],
            "why": e["why"],
            "evidence": [(k.replace("_", " "), v) for k, v in _flatten(e["evidence"])],
        }
        for e in errata
    ]


def _git(repo: Path, *args) -> str:
    try:
        return subprocess.run(
            ["git", "-C", str(repo), *args], capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance_section(cfg: dict, repo: Path, results: Path | None = None) -> dict:
    commit = _git(repo, "rev-parse", "HEAD")
    dirty = _git(repo, "status", "--porcelain", "--untracked-files=no")
    prov = {}
    if results is not None and (results / "provenance.json").is_file():
        prov = json.loads((results / "provenance.json").read_text())
    pkgs = prov.get("packages", {})
    rows = [
        ("git commit", commit + (" (uncommitted changes)" if dirty and dirty != "unknown" else "")),
        ("config hash (sha256, canonical JSON)", config_hash(cfg)),
        ("python", platform.python_version()),
        ("platform", platform.platform()),
    ]
    if prov:
        rows += [
            ("CPU", f"{prov['cpu']['model']} ({prov['cpu']['count']} logical CPUs)"),
            ("numba target", ", ".join(f"{k} {v}" for k, v in prov["numba_target"].items() if v)),
        ]
    for name in ("afhsm", "numpy", "scipy", "numba", "matplotlib", "control", "snakemake", "jupytext", "salib"):
        if name in pkgs:
            rows.append((name, pkgs[name]))
        else:
            try:
                rows.append((name, metadata.version(name)))
            except metadata.PackageNotFoundError:
                pass
    return {
        "rows": rows,
        "n_packages": len(pkgs),
        "packages": ", ".join(f"{k} {v}" for k, v in pkgs.items()) if pkgs else None,
    }


#: nbconvert's page loads require.js and MathJax from a CDN; the report is offline and
#: self-contained, so those script tags are dropped (the notebooks' text and figures stay)
_SCRIPT = re.compile(r"<script\b[^>]*>.*?</script>", re.I | re.S)


def _offline(page: str) -> str:
    """A notebook page without the scripts that fetch anything from the network."""
    return _SCRIPT.sub(lambda m: "" if re.search(r"https?://", m.group(0)) else m.group(0), page)


def notebooks_section(notebooks) -> list[dict]:
    """The executed notebook pages (each embedded whole as an iframe's ``srcdoc``)."""
    return [{"name": nb.stem, "page": _offline(nb.read_text())} for nb in map(Path, notebooks)]
