"""The house rules, read from the package's source: no module over 500 lines, no function over
80, the contract's constants written once — 1 G, the inch and the input topics' names
each in its one home (code literals; docstrings and comments may quote them) —, no import
cycle among the modules' top-level imports, and no private name (``_x``) of one module used
by another."""

import ast
import io
import tokenize
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "atb_neck_ros"
MAX_MODULE, MAX_FUNCTION = 500, 80
HOMES = {"9.80665": "model/segments.py", "0.0254": "model/segments.py",
         '"/seat/imu"': "topics.py", '"/chest/imu"': "topics.py", '"/head/imu"': "topics.py",
         '"/head/position"': "topics.py", '"/chest/position"': "topics.py"}


def _sources():
    return [(p, p.read_text()) for p in sorted(PKG.rglob("*.py"))]


def test_no_module_over_500_lines():
    long = {str(p.relative_to(PKG)): n for p, s in _sources()
            if (n := len(s.splitlines())) > MAX_MODULE}
    assert not long, long


def test_no_function_over_80_lines():
    long = {}
    for p, s in _sources():
        for node in ast.walk(ast.parse(s)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION:
                    long[f"{p.relative_to(PKG)}:{node.lineno} {node.name}"] = n
    assert not long, long


def _docstring_lines(src):
    lines = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                lines.update(range(body[0].lineno, body[0].end_lineno + 1))
    return lines


def literal_homes(sources) -> dict:
    """literal -> the files (relative to the package) whose code writes it."""
    found = {}
    for p, s in sources:
        doc = _docstring_lines(s)
        for t in tokenize.generate_tokens(io.StringIO(s).readline):
            if t.string in HOMES and t.start[0] not in doc:
                found.setdefault(t.string, set()).add(str(p.relative_to(PKG)))
    return found


def test_each_constant_has_one_home():
    away = {lit: sorted(f for f in files if f != HOMES[lit])
            for lit, files in literal_homes(_sources()).items()}
    away = {k: v for k, v in away.items() if v}
    assert not away, away


def test_the_literal_finder_finds_a_stray_constant():
    src = 'x = 9.80665\n"""9.80665 in a docstring"""\ny = "/head/imu"  # "/seat/imu"\n'
    assert literal_homes([(PKG / "stray.py", src)]) == {"9.80665": {"stray.py"},
                                                        '"/head/imu"': {"stray.py"}}


def _module_name(p: Path) -> str:
    parts = list(p.relative_to(PKG.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph(sources) -> dict:
    """module -> the package's modules it imports at import time (top level, ``if``/``try``
    blocks included; imports inside functions are deferred and cannot cycle at import)."""
    names = {_module_name(p) for p, _ in sources}
    graph = {}
    for p, s in sources:
        me = _module_name(p)
        pkg = me if p.name == "__init__.py" else me.rpartition(".")[0]
        deps = set()
        for top in ast.parse(s).body:
            for node in ast.walk(top) if isinstance(top, (ast.If, ast.Try)) else (top,):
                if isinstance(node, ast.ImportFrom):
                    base = pkg.split(".")[:len(pkg.split(".")) - node.level + 1] if node.level \
                        else []
                    mod = ".".join(base + ([node.module] if node.module else []))
                    for a in node.names:
                        sub = f"{mod}.{a.name}"
                        deps.add(sub if sub in names else mod)
                elif isinstance(node, ast.Import):
                    deps.update(a.name for a in node.names)
        graph[me] = {d for d in deps if d in names and d != me}
    return graph


def cycles(graph: dict) -> list:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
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
            while not comp or comp[-1] != v:
                comp.append(stack.pop())
                on.discard(comp[-1])
            if len(comp) > 1:
                out.append(sorted(comp))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle():
    assert not cycles(import_graph(_sources()))


def test_the_cycle_finder_finds_a_cycle():
    a, b, c = PKG / "a.py", PKG / "b.py", PKG / "c.py"
    srcs = [(a, "from . import b\n"), (b, "if True:\n    from .c import x\n"),
            (c, "import atb_neck_ros.a\ndef f():\n    from . import b\n")]
    assert cycles(import_graph(srcs)) == [["atb_neck_ros.a", "atb_neck_ros.b", "atb_neck_ros.c"]]
    assert not cycles(import_graph(srcs[:2] + [(c, "def f():\n    from . import a\n")]))


def private_uses(sources) -> list:
    """``file:line module._name`` wherever a module reaches a private name of another
    (``from m import _x`` or ``m._x`` on an imported module or name)."""
    out = []
    for p, s in sources:
        tree, imported = ast.parse(s), set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for a in node.names:
                    private = a.name.startswith("_") and not a.name.startswith("__")
                    if isinstance(node, ast.ImportFrom) and private:
                        out.append(f"{p.relative_to(PKG)}:{node.lineno} {node.module}.{a.name}")
                    imported.add((a.asname or a.name).split(".")[0])
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in imported and node.attr.startswith("_")
                    and not node.attr.startswith("__")):
                out.append(f"{p.relative_to(PKG)}:{node.lineno} {node.value.id}.{node.attr}")
    return out


def test_no_private_name_crosses_a_module():
    assert not private_uses(_sources())


def test_the_private_finder_finds_one():
    src = "from . import envelope as env\nfrom .x import _y\nz = env._limit(1)\nw = env.__doc__\n"
    assert private_uses([(PKG / "p.py", src)]) == ["p.py:2 x._y", "p.py:3 env._limit"]
