#!/usr/bin/env python3
"""No import circle inside a crate (ARCHITECTURE.md, "The rooms of analysis/src").

The file-level graph of the `crate::`, `super::` and `self::` paths of each crate's `src/` (in
`use` trees and in code; comments and a trailing `#[cfg(test)] mod tests` left out) must have no
cycle. A path names the longest module prefix it reaches. The crate root (lib.rs / main.rs) is
left out: it only declares and re-exports. Prints each circle and exits 1 when there is one.

Usage: python3 .ci/import_circles.py analysis/src control/src ident/src src python/src
"""
import os
import re
import sys

PATH = re.compile(r"\b((?:crate|super|self)(?:::\w+)+)")
USE_TREE = re.compile(r"use\s+((?:crate|super|self)(?:::\w+)*)::\{([^;]*)\};", re.S)


def modules(src):
    """Module path (tuple of names) -> file, for every .rs file under `src`."""
    mods = {}
    for root, _, files in os.walk(src):
        for name in files:
            if not name.endswith(".rs"):
                continue
            path = os.path.join(root, name)
            parts = os.path.relpath(path, src)[:-3].split(os.sep)
            if parts[-1] in ("mod", "lib", "main"):
                parts = parts[:-1]
            if parts and parts[-1] == "tests":
                continue
            mods[tuple(parts)] = path
    return mods


def code(text):
    """The text without comment lines and without the unit-test module at its end."""
    text = "\n".join(l for l in text.split("\n") if not l.strip().startswith("//"))
    end = text.find("#[cfg(test)]\nmod tests")
    return text if end < 0 else text[:end]


def paths(text):
    """Every path the text names, as lists of segments (use trees expanded one level)."""
    out = [m.group(1).split("::") for m in PATH.finditer(text)]
    for m in USE_TREE.finditer(text):
        base = m.group(1).split("::")
        out += [base + [item] for item in re.findall(r"\b(\w+)(?:::\w+)*", m.group(2))]
    return out


def absolute(here, path):
    """`path` (starting with crate, self or super) seen from module `here`, from the crate root."""
    if path[0] == "crate":
        return path[1:]
    if path[0] == "self":
        return list(here) + path[1:]
    base, i = list(here), 0
    while i < len(path) and path[i] == "super":
        base, i = base[:-1], i + 1
    return base + path[i:]


def graph(src):
    mods = modules(src)
    edges = {m: set() for m in mods}
    for mod, file in mods.items():
        for path in paths(code(open(file, encoding="utf-8").read())):
            full = absolute(mod, path)
            target = next(
                (tuple(full[:k]) for k in range(len(full), 0, -1) if tuple(full[:k]) in mods),
                None,
            )
            if target is not None and target != mod:
                edges[mod].add(target)
    return edges


def circles(edges):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    sys.setrecursionlimit(10000)

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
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
                out.append(comp)

    for v in edges:
        if v not in index:
            visit(v)
    return out


found = False
for crate in sys.argv[1:]:
    for comp in circles(graph(crate)):
        found = True
        print(f"{crate}: import circle " + " <-> ".join("::".join(m) for m in comp))
sys.exit(1 if found else 0)
