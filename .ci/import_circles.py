#!/usr/bin/env python3
"""No import circle inside a crate (ARCHITECTURE.md, "The rooms of analysis/src"): the file-level
graph of `crate::`, `super::` and `self::` paths (in `use` trees and in code, comments and
`#[cfg(test)] mod tests` left out) of each crate's src/ has no cycle. The crate root (lib.rs /
main.rs) is left out: it only declares and re-exports. Exit 1 and print each circle otherwise.

Usage: python3 .ci/import_circles.py analysis/src control/src ident/src src
"""
import os
import re
import sys
def modules(src):
    mods={}
    for root,_,files in os.walk(src):
        for f in files:
            if not f.endswith('.rs'): continue
            p=os.path.join(root,f); rel=os.path.relpath(p,src)[:-3].split(os.sep)
            if rel[-1] in ('mod','lib','main'): rel=rel[:-1]
            if rel and rel[-1]=='tests': continue
            mods[tuple(rel)]=p
    return mods
def strip_tests(text):
    text="\n".join(l for l in text.split("\n") if not l.strip().startswith("//"))
    i=text.find('#[cfg(test)]\nmod tests')
    return text if i<0 else text[:i]
def resolve(mods, path):
    # longest prefix that is a module
    for k in range(len(path),-1,-1):
        if tuple(path[:k]) in mods: return tuple(path[:k])
    return None
def paths_in(text):
    out=[]
    # expand use trees roughly: take prefix before '{'
    for m in re.finditer(r'\b((?:crate|super|self)(?:::\w+)+)', text):
        out.append(m.group(1).split('::'))
    for m in re.finditer(r'use\s+((?:crate|super|self)(?:::\w+)*)::\{([^;]*)\};', text, re.S):
        base=m.group(1).split('::')
        for item in re.findall(r'\b(\w+)(?:::\w+)*', m.group(2)):
            out.append(base+[item])
    return out
def graph(src):
    mods=modules(src); g={k:set() for k in mods}
    for mod,p in mods.items():
        text=strip_tests(open(p).read())
        is_dir=os.path.basename(p) in ('mod.rs','lib.rs','main.rs')
        here=list(mod) if is_dir else list(mod)  # module path of this file
        for path in paths_in(text):
            if path[0]=='crate': full=path[1:]
            elif path[0]=='self': full=here+path[1:]
            else:
                base=here[:]
                i=0
                while i<len(path) and path[i]=='super': base=base[:-1]; i+=1
                full=base+path[i:]
            t=resolve(mods, full)
            if t is not None and t!=mod and not (len(t)<len(mod) and mod[:len(t)]==t and t==()):
                g[mod].add(t)
    return g
def sccs(g):
    idx={}; low={}; st=[]; on=set(); res=[]; c=[0]
    sys.setrecursionlimit(10000)
    def f(v):
        idx[v]=low[v]=c[0]; c[0]+=1; st.append(v); on.add(v)
        for w in g[v]:
            if w not in idx: f(w); low[v]=min(low[v],low[w])
            elif w in on: low[v]=min(low[v],idx[w])
        if low[v]==idx[v]:
            comp=[]
            while True:
                w=st.pop(); on.discard(w); comp.append(w)
                if w==v: break
            if len(comp)>1: res.append(comp)
    for v in g:
        if v not in idx: f(v)
    return res
found = False
for crate in sys.argv[1:]:
    for comp in sccs(graph(crate)):
        found = True
        print(f"{crate}: import circle " + " <-> ".join("::".join(m) for m in comp))
sys.exit(1 if found else 0)
