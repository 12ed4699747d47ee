"""The documentation as a user reads it: README.md and docs/*.md, their sections, the commands
they tell a user to type and the outputs they quote.

Two promises are checked statically (``test/test_readme.py``) and kept by the tests that run
the docs:

* every command a doc tells a user to type is run by some test, which declares it::

      @pytest.mark.readme("atb-neck compare")      # one or more command prefixes

* every output a doc quotes (a fenced ``text`` block) is compared with what the command prints
  by some test, which declares the section and calls :func:`check_quoted`::

      @pytest.mark.quotes("Adding an effect the library does not have")
      def test_tutorial(...):
          out = run(...)
          check_quoted(quoted_blocks("Adding an effect the library does not have")[0], out)

A command is a line of a code block (indented, or fenced as sh/bash/console/shell) starting
with ``atb-neck``, ``./scripts/``, ``. .venv/bin/activate``, ``pytest``, ``python`` or
``head_neck_node``; a ``# comment`` is ignored. ``ros2``/``colcon`` lines are not checked (no
ros2cli here).
"""

import ast
import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
STARTS = ("atb-neck", "./scripts/", ". .venv/bin/activate", "pytest", "python", "head_neck_node")
COMMAND_LANGS = ("", "sh", "bash", "console", "shell")
OUTPUT_LANG = "text"


def doc_files():
    """README.md first, then docs/*.md in name order."""
    return [README, *sorted((ROOT / "docs").glob("*.md"))]


def blocks(text):
    """[(heading, language, [lines])] for every code block of a Markdown text."""
    lines = text.splitlines()
    out, heading, k = [], "", 0
    while k < len(lines):
        ln = lines[k]
        if ln.startswith("#"):
            heading = ln.lstrip("#").strip()
        if ln.startswith("```"):
            lang, body = ln[3:].strip(), []
            k += 1
            while k < len(lines) and not lines[k].startswith("```"):
                body.append(lines[k])
                k += 1
            out.append((heading, lang, body))
        elif ln.startswith("    ") and (k == 0 or not lines[k - 1].strip()):
            body = []
            while k < len(lines) and (lines[k].startswith("    ") or not lines[k].strip()):
                body.append(lines[k][4:])
                k += 1
            out.append((heading, "", body))
            continue
        k += 1
    return out


def commands(text, comments=False):
    """The command lines of a text's code blocks, in order; their ``# comments`` stripped
    unless ``comments`` (where a comment says what the user should see, e.g. "exit 2")."""
    out = []
    for _, lang, body in blocks(text):
        if lang not in COMMAND_LANGS:
            continue
        for ln in body:
            cmd = ln.split(" #", 1)[0].strip()
            if cmd.startswith(STARTS):
                out.append(ln.strip() if comments else cmd)
    return out


def all_commands():
    """[(doc path, command)] over README.md and docs/."""
    return [(p, c) for p in doc_files() for c in commands(p.read_text())]


def section(title):
    """The text of the section headed ``title`` (any level) in README.md or docs/, up to the
    next heading of the same or a higher level. A missing heading fails with where it looked."""
    for path in doc_files():
        lines = path.read_text().splitlines()
        for k, ln in enumerate(lines):
            m = re.match(r"^(#+)\s+(.*)$", ln)
            if m and m.group(2).strip() == title:
                level, body = len(m.group(1)), []
                for nxt in lines[k + 1:]:
                    h = re.match(r"^(#+)\s", nxt)
                    if h and len(h.group(1)) <= level:
                        break
                    body.append(nxt)
                return "\n".join(body) + "\n"
    raise AssertionError(f"no section {title!r} in " + ", ".join(p.name for p in doc_files()))


def section_commands(title, comments=False):
    """The commands of one section, as written (:func:`commands`)."""
    return commands(section(title), comments)


def quoted_blocks(title=None, text=None):
    """The quoted outputs (```text blocks) of a section, or of ``text``."""
    src = text if text is not None else section(title)
    return [body for _, lang, body in blocks(src) if lang == OUTPUT_LANG]


def all_quoted():
    """[(doc path, heading)] of every quoted output in README.md and docs/."""
    return [(p, h) for p in doc_files() for h, lang, _ in blocks(p.read_text())
            if lang == OUTPUT_LANG]


ELIDE = "…"
PLACEHOLDERS = {"<time>": r"\d{8}_\d{6}", "<domain>": r"\d+"}
# a decimal number standing on its own (not part of a name like l7_0.5 or a version 1.2.3)
DECIMAL = re.compile(r"(?<![\w.])-?\d+\.(\d+)(?:[eE]([-+]?\d+))?(?!\.?\w)")


def _decimal_rx(digits, exp):
    """What a decimal printed with ``digits`` decimals (and an exponent if ``exp``) looks like:
    the same format, any value."""
    return (r"(?<![\w.])(-?\d+\.\d{%d}" % digits + (r"[eE][-+]?\d+" if exp else "")
            + r")(?!\d)")


def _pattern(line):
    """(regex, [(quoted value, unit)]) of a quoted line: the regex matches the text exactly and
    each decimal number in the same format, capturing it; ``unit`` is one unit in its last
    printed digit (what :func:`numbers_agree` allows)."""
    parts = re.split("(" + "|".join(map(re.escape, [ELIDE, *PLACEHOLDERS])) + ")", line.strip())
    rx, nums = [], []
    for p in parts:
        if p == ELIDE:
            rx.append(".*?")
        elif p in PLACEHOLDERS:
            rx.append(PLACEHOLDERS[p])
        else:
            k = 0
            for m in DECIMAL.finditer(p):
                digits, exp = len(m.group(1)), m.group(2)
                rx += [re.escape(p[k:m.start()]), _decimal_rx(digits, exp is not None)]
                nums.append((float(m.group(0)), 10.0 ** (int(exp or 0) - digits)))
                k = m.end()
            rx.append(re.escape(p[k:]))
    # a run of spaces matches any run of whitespace (one \s+: consecutive ones backtrack
    # exponentially on a line that does not match)
    return re.compile(re.sub(r"(?:\\ )+", lambda _: r"\s+", "".join(rx)) + r"\Z"), nums


def numbers_agree(quoted, printed, unit):
    """A printed decimal agrees with the quoted one within one unit in the last printed digit:
    both are roundings of values a floating-point sum away from each other, which can straddle
    a rounding boundary (186.885 prints as 186.88 on one machine, 186.89 on another)."""
    return abs(float(printed) - quoted) <= unit * (1 + 1e-9)


def line_matches(quoted_line, printed_line):
    """A quoted line and a printed one agree: text (words, integers, punctuation) exactly, a
    run of spaces as any run of whitespace, ``…`` as any text, and each decimal number in the
    same format within one unit in its last digit (:func:`numbers_agree`)."""
    rx, nums = _pattern(quoted_line)
    m = rx.match(printed_line.strip())
    return bool(m) and all(numbers_agree(q, got, unit)
                           for (q, unit), got in zip(nums, m.groups()))


def check_quoted(quoted, actual):
    """The quoted output is what the command printed, line for line (blank lines ignored):
    ``…`` inside a line stands for any text, a line that is only ``…`` for any number of lines
    (progress, a long list), ``<time>`` for a run's time stamp; a decimal number agrees within
    one unit in its last printed digit (:func:`line_matches`). Raises AssertionError naming
    the first line that differs."""
    want = [q for q in quoted if q.strip()]
    got = [a for a in (actual.splitlines() if isinstance(actual, str) else actual) if a.strip()]

    def match(i, j):
        if i == len(want):
            return j == len(got)
        if want[i].strip() == ELIDE:
            return any(match(i + 1, jj) for jj in range(j, len(got) + 1))
        return j < len(got) and line_matches(want[i], got[j]) and match(i + 1, j + 1)

    if match(0, 0):
        return
    # say where: the longest prefix of the quote that matches in order
    j = 0
    for i, q in enumerate(want):
        if q.strip() == ELIDE:
            continue
        hits = [jj for jj in range(j, len(got)) if line_matches(q, got[jj])]
        if not hits:
            raise AssertionError(f"the docs quote {q.strip()!r} (quoted line {i + 1}); the "
                                 f"command printed instead:\n" + "\n".join(got[j:j + 12]))
        j = hits[0] + 1
    raise AssertionError("the docs' quote and the output differ in lines the quote does not "
                         "elide with '…':\n" + "\n".join(got))


def declared(mark):
    """[(string, test file)] for every string given to ``pytest.mark.<mark>(...)`` in test/."""
    found = []
    for path in (ROOT / "test").rglob("*.py"):
        tree = ast.parse(path.read_text(), str(path))
        consts = {t.id: n.value.value for n in tree.body if isinstance(n, ast.Assign)
                  and isinstance(n.value, ast.Constant) and isinstance(n.value.value, str)
                  for t in n.targets if isinstance(t, ast.Name)}    # SECTION = "..." markers
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and ast.unparse(node.func) == f"pytest.mark.{mark}":
                for a in node.args:
                    if isinstance(a, ast.Constant) and isinstance(a.value, str):
                        found.append((a.value, path.relative_to(ROOT)))
                    elif isinstance(a, ast.Name) and a.id in consts:
                        found.append((consts[a.id], path.relative_to(ROOT)))
    return found


def covers(marker, command):
    """A ``readme`` marker covers a command when its words are the command's first words; an
    ``atb-neck`` marker must name the subcommand."""
    m, c = marker.split(), command.split()
    if m[:1] == ["atb-neck"] and len(m) < 2:
        return False
    return c[:len(m)] == m


def run_atb_neck(cmds, cwd, links=("bags", "config"), timeout=900):
    """Run ``atb-neck`` command lines as a user types them, in ``cwd`` (a temporary directory
    where ``links`` point at the repository's folders, so relative paths hold and outputs stay
    out of the tree); each must succeed. Returns their stdout, in order."""
    for d in links:
        if not (Path(cwd) / d).exists():
            (Path(cwd) / d).symlink_to(ROOT / d)
    out = []
    for c in cmds:
        p = subprocess.run([sys.executable, "-m", "atb_neck_ros.cli", *shlex.split(c)[1:]],
                           cwd=cwd, capture_output=True, text=True, timeout=timeout)
        assert p.returncode == 0, (c, p.stderr[-2000:])
        out.append(p.stdout)
    return out
