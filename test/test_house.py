"""The house rules, read from the package's source: no module over 500 lines, no function over
80, and the contract's constants written once — 1 G, the inch and the input topics' names
each in its one home (code literals; docstrings and comments may quote them)."""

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
