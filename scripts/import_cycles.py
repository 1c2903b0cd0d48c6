#!/usr/bin/env python3
"""Module-level import graph of a Rust crate and its cycles.

Usage: import_cycles.py CRATE_SRC_DIR [CRATE_SRC_DIR ...] [--forbid FROM_PREFIX=TO_PREFIX ...]

Each file is one module (`a/b.rs` and `a/b/mod.rs` are `crate::a::b`). An edge A -> B is any
path in A's code (outside `#[cfg(test)]` blocks and comments) that names module B: `crate::…`,
`super::…`, `self::…`, or a child declared with `mod x;` used as `x::…`. A path resolves to the
longest known module prefix, so `crate::stages::dfm_1dof::Foo` names `stages::dfm_1dof`.
An item a module only re-exports (`pub use child::X`) resolves to the module that defines it.
Edges from a module to its own descendants are the module tree (declaring, re-exporting and
delegating to children), not dependencies, and are left out; a child using its parent's items
(`super::Error`) is an edge, so a parent that defines what its children use and also imports
from outside its subtree what depends on it closes a cycle.

Prints every strongly connected component of more than one module (an import cycle), one line
each, and every forbidden edge (`--forbid stages=discovery` forbids stages::* -> discovery::*).
Exits 1 when there is either, 0 otherwise.
"""

import os
import re
import sys

PATH_RE = re.compile(r"\b(crate|super|self)((?:\s*::\s*(?:\w+|\{))+)")


def strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    # String literals can hold `crate::` in messages; blank them (escapes kept simple).
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text)
    return text


def strip_test_blocks(text: str) -> str:
    """Remove `#[cfg(test)] mod … { … }` blocks (tests may use anything)."""
    out = []
    i = 0
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(?:pub\s+)?mod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        out.append(text[i : m.start()])
        depth = 1
        j = m.end()
        while j < len(text) and depth:
            if text[j] == "{":
                depth += 1
            elif text[j] == "}":
                depth -= 1
            j += 1
        i = j
    out.append(text[i:])
    return "".join(out)


def module_of(root: str, path: str) -> tuple:
    rel = os.path.relpath(path, root)[:-3].split(os.sep)
    if rel[-1] == "mod":
        rel = rel[:-1]
    if rel in (["lib"], ["main"]):
        rel = []
    return tuple(rel)


def expand(seg: str) -> list:
    """Expand `a::{b, c::{d, e}}` into ['a::b', 'a::c::d', 'a::c::e']."""
    seg = re.sub(r"\s+", "", seg)
    depth = 0
    for k, ch in enumerate(seg):
        if ch == "{":
            if depth == 0:
                head, body = seg[:k], seg[k + 1 : seg.rindex("}")]
                parts, d, start = [], 0, 0
                for n, c in enumerate(body):
                    if c == "{":
                        d += 1
                    elif c == "}":
                        d -= 1
                    elif c == "," and d == 0:
                        parts.append(body[start:n])
                        start = n + 1
                parts.append(body[start:])
                res = []
                for p in parts:
                    if p:
                        res.extend(head + e for e in expand(p))
                return res
            depth += 1
    return [seg]


def use_statements(text: str):
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        yield m.group(1)


def resolve(modules: set, base: tuple, segs: list, reexports: dict, depth: int = 0):
    """Longest known module prefix of base + segs; an item a module only re-exports
    (`pub use child::X`) resolves to the module that defines it."""
    full = list(base) + [s for s in segs if s and s not in ("self", "*")]
    for n in range(len(full), -1, -1):
        m = tuple(full[:n])
        if m in modules:
            if n < len(full) and depth < 8:
                src = reexports.get(m, {}).get(full[n])
                if src is not None:
                    return resolve(modules, src[0], list(src[1]) + full[n + 1 :], reexports, depth + 1)
            return m
    return None


def absolute(me: tuple, kids: set, p: str):
    """(base module, rest of segments) of a path written in module `me`, or None."""
    segs = p.split("::")
    head, rest = segs[0], segs[1:]
    if head == "crate":
        return (), rest
    if head == "self":
        return me, rest
    if head == "super":
        base = me
        while segs and segs[0] == "super":
            base = base[:-1]
            segs = segs[1:]
        return base, segs
    if head in kids:
        return me, segs
    return None


def reexports_of(root: str, path: str, children: dict) -> dict:
    """Item name -> (base, segments) of each `pub use` in a file."""
    me = module_of(root, path)
    kids = children.get(me, set())
    text = strip_test_blocks(strip_comments(open(path, encoding="utf-8").read()))
    out = {}
    for m in re.finditer(r"\bpub(?:\([^)]*\))?\s+use\s+([^;]+);", text):
        for p in expand(m.group(1)):
            p = p.split(" as ")[0]
            a = absolute(me, kids, p)
            if a is not None and a[1] and a[1][-1] != "*":
                out[a[1][-1]] = (a[0], a[1][:-1])
    return out


def edges_of(root: str, path: str, modules: set, children: dict, reexports: dict) -> set:
    me = module_of(root, path)
    text = strip_test_blocks(strip_comments(open(path, encoding="utf-8").read()))
    paths = []
    for u in use_statements(text):
        paths.extend(expand(u))
    body = re.sub(r"\buse\s+[^;]+;", "", text)
    for m in PATH_RE.finditer(body):
        paths.append(m.group(1) + re.sub(r"\s+", "", m.group(2)).rstrip(":{"))
    kids = children.get(me, set())
    for m in re.finditer(r"\b(\w+)\s*::", body):
        if m.group(1) in kids:
            paths.append("self::" + m.group(1))
    out = set()
    for p in paths:
        a = absolute(me, kids, p.split(" as ")[0])
        if a is None:
            continue
        target = resolve(modules, a[0], a[1], reexports)
        # A module declaring, re-exporting or delegating to its own descendants is the module
        # tree itself, not a dependency; a descendant using its ancestor's items is one.
        if target is not None and target[: len(me)] != me:
            out.add(target)
    return out


def graph(root: str) -> dict:
    files = []
    for d, _, fs in os.walk(root):
        files.extend(os.path.join(d, f) for f in fs if f.endswith(".rs"))
    modules = {module_of(root, f) for f in files}
    children = {}
    for f in files:
        me = module_of(root, f)
        txt = strip_comments(open(f, encoding="utf-8").read())
        children[me] = set(re.findall(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;", txt, re.M))
    reexports = {module_of(root, f): reexports_of(root, f, children) for f in files}
    return {module_of(root, f): edges_of(root, f, modules, children, reexports) for f in files}


def sccs(g: dict) -> list:
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
            if w not in index:
                strong(w)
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
            out.append(comp)

    sys.setrecursionlimit(10000)
    for v in sorted(g):
        if v not in index:
            strong(v)
    return [sorted(c) for c in out if len(c) > 1]


def name(m: tuple) -> str:
    return "::".join(m) or "crate"


def main(argv) -> int:
    roots, forbids = [], []
    it = iter(argv)
    for a in it:
        if a == "--forbid":
            f, t = next(it).split("=")
            forbids.append((tuple(f.split("::")), tuple(t.split("::"))))
        else:
            roots.append(a)
    bad = 0
    for root in roots:
        g = graph(root)
        for comp in sccs(g):
            bad += 1
            print(f"cycle in {root}: " + " <-> ".join(name(m) for m in comp))
        for a, targets in sorted(g.items()):
            for b in sorted(targets):
                for f, t in forbids:
                    if a[: len(f)] == f and b[: len(t)] == t:
                        bad += 1
                        print(f"forbidden in {root}: {name(a)} -> {name(b)}")
    if not bad:
        print("no import cycles, no forbidden edges in " + ", ".join(roots))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
