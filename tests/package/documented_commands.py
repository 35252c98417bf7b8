"""The shell commands that README.md, docs/**/*.md and the configs' comments tell a user to run.

A command is a line of a fenced code block (any language but Python) or a ``#   `` comment line
of a YAML file under conf/ (where a trailing ``(note)`` annotates it), that starts with a program of :data:`PROGRAMS` (after ``VAR=value``
assignments). Continuation lines (trailing backslash) are joined, ``&&`` chains are split,
trailing ``# comments`` and usage-style optional parts (``[--opt VALUE]``) dropped.
"""
from __future__ import annotations

import pathlib
import re
import shlex
from dataclasses import dataclass

ROOT = pathlib.Path(__file__).resolve().parents[2]

PROGRAMS = ("python", "python3", ".venv/bin/python", "bash", "pip", "paraview", "ctest",
            "cmake", "pytest")
_ASSIGN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=")


@dataclass(frozen=True)
class Command:
    where: str
    """``file:line`` of the command's first line."""
    env: tuple[tuple[str, str], ...]
    argv: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.where}: {' '.join(self.argv)}"


def _split(text: str, where: str) -> list[Command]:
    out = []
    text = re.sub(r"\s\[-[^\]]*\]", "", text)     # "[--opt VALUE]": a usage line's optional part
    for part in re.split(r"\s&&\s", text):
        first = [w for w in part.split() if not _ASSIGN.match(w)][:1]
        if first != [] and first[0] not in PROGRAMS or not first:
            continue
        try:
            words = shlex.split(part, comments=True)
        except ValueError as exc:   # reported as a command no shell could run
            out.append(Command(where, (), ("<unparseable>", part.strip(), str(exc))))
            continue
        env = []
        while words and _ASSIGN.match(words[0]):
            k, v = words.pop(0).split("=", 1)
            env.append((k, v))
        if words and words[0] in PROGRAMS:
            out.append(Command(where, tuple(env), tuple(words)))
    return out


def _logical_lines(lines: list[tuple[int, str]]) -> list[tuple[int, str]]:
    out, buf, start = [], "", None
    for n, line in lines:
        if start is None:
            start = n
        if line.rstrip().endswith("\\"):
            buf += line.rstrip()[:-1] + " "
            continue
        out.append((start, buf + line))
        buf, start = "", None
    if buf:
        out.append((start, buf))
    return out


def markdown_commands(path: pathlib.Path) -> list[Command]:
    text = path.read_text(encoding="utf-8").splitlines()
    rel = path.relative_to(ROOT)
    cmds, block, lang = [], None, ""
    for n, line in enumerate(text, 1):
        fence = re.match(r"^\s*```(\S*)", line)
        if fence:
            if block is None:
                block, lang = [], fence.group(1).lower()
            else:
                if lang not in ("python", "py", "pycon", "yaml", "json", "toml", "text"):
                    for start, logical in _logical_lines(block):
                        cmds += _split(logical.strip(), f"{rel}:{start}")
                block = None
            continue
        if block is not None:
            block.append((n, line))
    return cmds


def yaml_comment_commands(path: pathlib.Path) -> list[Command]:
    rel = path.relative_to(ROOT)
    lines = [(n, line.split("#", 1)[1]) for n, line in
             enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             if line.lstrip().startswith("#   ")]
    cmds = []
    for start, logical in _logical_lines(lines):
        # "cmd args   (what it makes)": the configs' comments annotate a command in parentheses
        logical = re.sub(r"\s+\([^()]*\)\s*$", "", logical)
        cmds += _split(logical.strip(), f"{rel}:{start}")
    return cmds


def documented_commands() -> list[Command]:
    files = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    cmds = [c for f in files if f.exists() for c in markdown_commands(f)]
    cmds += [c for f in sorted((ROOT / "conf").rglob("*.yaml")) for c in yaml_comment_commands(f)]
    return cmds
