#!/usr/bin/env python3
"""No import circles inside a crate.

For each crate under crates/, every module's `use crate::…`, `crate::…`
paths and `super::…` paths are read as edges from the module to the module
that holds the item. Modules are compared as siblings: an edge between two
modules counts between their ancestors that are children of the same parent
(so `gaps/central.rs` using `counts.rs` is an edge `gaps -> counts`), and a
module's edges to its own ancestors or descendants (a folder's `mod.rs`
re-exporting its children, a child implementing its parent's type) are the
folder's inside business and do not count. Any cycle among siblings fails.

    python3 .ci/check_imports.py [crates/NAME ...]
"""
import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def module_files(src):
    """{module path tuple: file} of a crate's src folder."""
    out = {}
    for dirpath, _, files in os.walk(src):
        for f in files:
            if not f.endswith(".rs"):
                continue
            full = os.path.join(dirpath, f)
            rel = os.path.relpath(full, src)[:-3].split(os.sep)
            if rel in (["lib"], ["main"]):
                path = ()
            elif rel[-1] == "mod":
                path = tuple(rel[:-1])
            else:
                path = tuple(rel)
            if path and path[0] == "bin":
                continue
            out[path] = full
    return out


def strip(text):
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r'"(\\.|[^"\\])*"', '""', text)
    # test modules may use anything
    return text


def paths_in(text):
    """Every `crate::a::b…` / `super::…` / `self::…` path, with `use` groups expanded."""
    found = []

    def expand(prefix, body):
        # body: the inside of a `{…}` group
        depth, cur, items = 0, "", []
        for ch in body:
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            if ch == "," and depth == 0:
                items.append(cur)
                cur = ""
            else:
                cur += ch
        items.append(cur)
        for it in items:
            it = it.strip()
            if not it:
                continue
            m = re.match(r"([\w:]*?)::\{(.*)\}$", it, flags=re.S)
            if m:
                expand(prefix + [p for p in m.group(1).split("::") if p], m.group(2))
            else:
                found.append(prefix + [p.strip() for p in it.split(" as ")[0].split("::") if p.strip()])

    for m in re.finditer(r"\buse\s+((?:crate|super|self)(?:::\w+)*)::\{", text):
        start = m.end()
        depth, i = 1, start
        while i < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        expand(m.group(1).split("::"), text[start : i - 1])
    for m in re.finditer(r"\b((?:crate|super|self)(?:::\w+)+)", text):
        found.append(m.group(1).split("::"))
    return found


def resolve(path, here, modules):
    """The module a path names an item of, as a tuple."""
    if path[0] == "crate":
        base, rest = (), path[1:]
    elif path[0] == "self":
        base, rest = here, path[1:]
    else:
        base = here
        while path and path[0] == "super":
            base = base[:-1]
            path = path[1:]
        rest = path
    mod = base
    for seg in rest:
        if mod + (seg,) in modules:
            mod = mod + (seg,)
        else:
            break
    return mod


def cycles(edges, nodes):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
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
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in nodes:
        if v not in index:
            strong(v)
    return out


def check_crate(crate):
    src = os.path.join(crate, "src")
    modules = module_files(src)
    edges = {}
    why = {}
    for here, f in modules.items():
        text = strip(open(f, encoding="utf-8").read())
        # `#[cfg(test)] mod tests { … }` blocks at the end of a file are tests, not the module's imports
        cut = re.search(r"#\[cfg\(test\)\]\s*mod\s+\w+\s*\{", text)
        if cut:
            text = text[: cut.start()]
        for p in paths_in(text):
            there = resolve(p, here, modules)
            # compare as siblings under the deepest common ancestor
            k = 0
            while k < min(len(here), len(there)) and here[k] == there[k]:
                k += 1
            if k == len(here) or k == len(there):
                continue  # ancestor or descendant
            a, b = here[: k + 1], there[: k + 1]
            edges.setdefault(a, set()).add(b)
            why.setdefault((a, b), f"{os.path.relpath(f, ROOT)}: {'::'.join(p)}")
    bad = cycles(edges, sorted(set(edges) | {b for s in edges.values() for b in s}))
    for comp in bad:
        names = ["::".join(c) for c in comp]
        print(f"{os.path.relpath(crate, ROOT)}: import circle among {', '.join(names)}")
        members = set(comp)
        for a in comp:
            for b in sorted(edges.get(a, ())):
                if b in members:
                    print(f"    {'::'.join(a)} -> {'::'.join(b)}  ({why[(a, b)]})")
    return len(bad)


def main():
    crates = sys.argv[1:] or sorted(
        os.path.join(ROOT, "crates", c) for c in os.listdir(os.path.join(ROOT, "crates"))
    )
    total = sum(check_crate(c) for c in crates)
    if total:
        print(f"{total} import circle(s)")
        sys.exit(1)
    print(f"no import circles in {len(crates)} crates")


main()
