"""The package's imports, read from its source (no import executed): no import cycle, no
``__init__.py`` that does more than re-export, no private name (``_x``) used across modules.

Every ``import`` counts, also one inside a function: a deferred import hides a cycle from
Python's loader, not from a reader.
"""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "atb_neck_ros"
THIN_INIT_LINES = 60


def _modules(root=PKG):
    """module name -> (path, is a package)."""
    out = {}
    for p in sorted(root.rglob("*.py")):
        parts = list(p.relative_to(root.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (p, is_pkg)
    return out


def _absolute(module, is_pkg, node):
    """The absolute module an ``ImportFrom`` names."""
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(mods):
    """module -> list of (imported module, name or None, line): every import in the package
    of a package module; ``from pkg import sub`` names the submodule."""
    out = {}
    for mod, (path, is_pkg) in mods.items():
        found = []
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found += [(a.name, None, node.lineno) for a in node.names
                          if a.name.split(".")[0] == PKG.name]
            elif isinstance(node, ast.ImportFrom):
                target = _absolute(mod, is_pkg, node)
                if target.split(".")[0] != PKG.name:
                    continue
                for a in node.names:
                    sub = f"{target}.{a.name}"
                    found.append((sub, None, node.lineno) if sub in mods else
                                 (target, a.name, node.lineno))
        out[mod] = found
    return out


def _cycles(graph):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, comps, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return comps


def _graph(mods):
    return {m: sorted({t for t, _, _ in imps if t in mods and t != m})
            for m, imps in _imports(mods).items()}


def _private_uses(mods):
    """(module, other module, name, line) where a module imports, or reads off an imported
    module, a private name of another."""
    out = []
    imports = _imports(mods)
    for mod, (path, is_pkg) in mods.items():
        tree = ast.parse(path.read_text(), str(path))
        submodules = {}          # the name a module of the package is bound to here -> module
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                target = _absolute(mod, is_pkg, node)
                for a in node.names:
                    if f"{target}.{a.name}" in mods:
                        submodules[a.asname or a.name] = f"{target}.{a.name}"
            elif isinstance(node, ast.Import):
                submodules.update({a.asname: a.name for a in node.names
                                   if a.asname and a.name in mods})
        for target, name, line in imports[mod]:
            if name and name.startswith("_") and not name.startswith("__"):
                out.append((mod, target, name, line))
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.attr.startswith("_") and not node.attr.startswith("__"):
                target = submodules.get(node.value.id)
                if target and target != mod:
                    out.append((mod, target, node.attr, node.lineno))
    return out


def _defines_code(path):
    """Whether a module body holds more than a docstring, imports and ``__all__``."""
    for node in ast.parse(path.read_text(), str(path)).body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            continue
        if isinstance(node, ast.Assign) and [getattr(t, "id", None) for t in node.targets] \
                == ["__all__"]:
            continue
        return True
    return False


def test_no_import_cycle():
    assert _cycles(_graph(_modules())) == []


def test_init_files_only_re_export():
    fat = [str(p.relative_to(PKG.parent)) for p, is_pkg in _modules().values()
           if is_pkg and len(p.read_text().splitlines()) > THIN_INIT_LINES and _defines_code(p)]
    assert fat == []


def test_no_private_name_across_modules():
    assert _private_uses(_modules()) == []


# --- the checks themselves find what they look for ------------------------------------------

def _package(tmp_path, files):
    root = tmp_path / PKG.name
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    return _modules(root)


def test_a_deferred_import_cycle_is_found(tmp_path):
    mods = _package(tmp_path, {"__init__.py": "", "a.py": "from . import b\n",
                               "b.py": "def f():\n    from .a import x\n"})
    assert _cycles(_graph(mods)) == [[f"{PKG.name}.a", f"{PKG.name}.b"]]


def test_private_imports_are_found(tmp_path):
    mods = _package(tmp_path, {"__init__.py": "", "a.py": "_x = 1\n",
                               "b.py": "from .a import _x\n",
                               "c.py": "from . import a\ny = a._x\n",
                               "d.py": "from . import a as env\ny = env._x\n",
                               "e.py": "import atb_neck_ros.a as m\ny = m._x\n"})
    assert sorted(u[:3] for u in _private_uses(mods)) == [
        (f"{PKG.name}.{m}", f"{PKG.name}.a", "_x") for m in "bcde"]


@pytest.mark.parametrize("body,fat", [("from .a import x\n__all__ = ['x']\n", False),
                                      ("def f():\n    pass\n", True)])
def test_code_in_an_init_is_found(tmp_path, body, fat):
    mods = _package(tmp_path, {"__init__.py": '"""doc"""\n' + body + "#\n" * 70})
    assert _defines_code(mods[PKG.name][0]) is fat
