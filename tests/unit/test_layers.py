"""The package imports downward only (issue 11, build item 3).

Every module's imports, including those inside functions (lazy imports count) and
``importlib.import_module("rlvstab...")`` with a literal name, are parsed with :mod:`ast`; a
module may import its own layer or a lower one, never a higher one.
``rlvstab/__init__.py`` is exempt (the public API aggregator, its lazy attributes point
anywhere); ``rlvstab/__main__.py`` sits with the CLI.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import rlvstab

ROOT = Path(rlvstab.__file__).resolve().parent

#: Lowest first; a module may import modules of its own layer or of lower ones.
LAYERS = (
    ("errors", "units", "io_utils", "data"),   # data: the embedded files
    ("frames",),
    ("environment", "vehicle", "control"),
    ("config",),
    ("dynamics", "guidance"),
    ("sim",),
    ("missions",),
    ("analysis",),
    ("campaign",),
    ("studies", "cache"),       # cache: the disk store the studies use
    ("validation",),
    ("reporting", "plots_mc"),  # plots_mc: a reporting module (moving into reporting/)
    ("commands", "cli", "__main__"),
)

#: Known upward imports still to be removed: (importing module, imported module) -> who
#: removes it.  Shrinks as the work packages of issue 11 merge; empty when done.
ALLOWED: dict[tuple[str, str], str] = {
}


def _rank(module: str) -> int | None:
    """Layer index of a dotted module name ``rlvstab.x.y`` (None: not placed)."""
    parts = module.split(".")
    if parts[0] != "rlvstab" or len(parts) < 2:
        return None
    for i, names in enumerate(LAYERS):
        if parts[1] in names:
            return i
    return None


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_module(dotted: str) -> bool:
    rel = Path(*dotted.split(".")[1:])
    return (ROOT / rel).with_suffix(".py").exists() or (ROOT / rel / "__init__.py").exists()


def _imports(path: Path) -> set[str]:
    """Dotted names of the rlvstab modules ``path`` imports (anywhere in the file)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:   # "from rlvstab import frames" imports rlvstab.frames
                sub = f"{mod}.{a.name}"
                out.add(sub if _is_module(sub) else mod)
        elif (isinstance(node, ast.Call) and node.args
              and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module"
              and isinstance(node.args[0], ast.Constant)
              and isinstance(node.args[0].value, str)):
            out.add(node.args[0].value)   # importlib.import_module("rlvstab.x") counts too
    return {m for m in out if m.startswith("rlvstab.")}


def _sources():
    return sorted(p for p in ROOT.rglob("*.py") if p != ROOT / "__init__.py")


def test_every_module_is_placed_in_a_layer():
    unplaced = [_module_name(p) for p in _sources() if _rank(_module_name(p)) is None]
    assert not unplaced, f"modules outside the layer list (add them to LAYERS): {unplaced}"


def _violations():
    found = {}
    for path in _sources():
        src = _module_name(path)
        r_src = _rank(src)
        if r_src is None:
            continue
        for target in _imports(path):
            r_dst = _rank(target)
            if r_dst is not None and r_dst > r_src:
                found[(src, target)] = f"{LAYERS[r_src][0]} -> {LAYERS[r_dst][0]}"
    return found


def test_imports_point_downward_only():
    bad = {k: v for k, v in _violations().items() if k not in ALLOWED}
    lines = [f"{a} imports {b} ({how})" for (a, b), how in sorted(bad.items())]
    assert not bad, "upward imports:\n" + "\n".join(lines)


def test_the_allow_list_holds_only_live_violations():
    stale = sorted(set(ALLOWED) - set(_violations()))
    assert not stale, f"remove these fixed entries from ALLOWED: {stale}"


@pytest.mark.parametrize("src, expected", [
    ("rlvstab.errors", 0), ("rlvstab.studies.flights", 9), ("rlvstab.commands.gains", 12),
])
def test_rank_of_known_modules(src, expected):
    assert _rank(src) == expected


def _empty_container(node) -> bool:
    """``{}``, ``[]``, ``dict()``, ``list()``, ``set()``: the start of a module-level memo."""
    if isinstance(node, (ast.Dict, ast.List, ast.Set)):
        return not (getattr(node, "keys", None) or getattr(node, "elts", None))
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id in ("dict", "list", "set", "OrderedDict", "defaultdict")
            and not node.args and not node.keywords)


def test_no_module_level_caches():
    """State is explicit (issue 11, build item 4): a memo is a Store passed in, never a
    module-level container filled at run time (``_CACHE = {}``) nor a cached function of
    arguments.  A zero-argument ``lru_cache`` (constant package data loaded once: the
    atmosphere and aero tables, the gravity model) cannot depend on what ran first."""
    found = []
    for path in _sources():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in tree.body:
            value = node.value if isinstance(node, (ast.Assign, ast.AnnAssign)) else None
            if value is not None and _empty_container(value):
                found.append(f"{_module_name(path)}:{node.lineno}")
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and (
                    node.args.args or node.args.kwonlyargs or node.args.vararg):
                for dec in node.decorator_list:
                    target = dec.func if isinstance(dec, ast.Call) else dec
                    name = getattr(target, "attr", getattr(target, "id", ""))
                    if name in ("lru_cache", "cache"):
                        found.append(f"{_module_name(path)}:{node.lineno} @{name}")
    assert not found, f"module-level caches: {found}"
