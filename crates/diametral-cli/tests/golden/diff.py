#!/usr/bin/env python3
"""Diffs two golden trees field by field: JSON numbers within $REL relative (default 1e-9,
the golden test's), text exact but for the numbers in it (within $REL), CSV numbers within $REL
of the column's largest magnitude. Prints every differing field; exit 1 if any.
Usage: diff.py OLD_DIR NEW_DIR (e.g. a copy of this directory before regenerate.sh, and this
directory after it)."""
import json, math, os, re, sys, csv
REL = float(os.environ.get("REL", "1e-9"))
NUM = re.compile(r'[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?')
def close(a, b, scale=0.0):
    return a == b or abs(a - b) <= REL * max(abs(a), abs(b), scale)
def text_same(a, b):
    if a == b: return True
    if NUM.sub('#', a) != NUM.sub('#', b): return False
    return all(close(float(x), float(y)) for x, y in zip(NUM.findall(a), NUM.findall(b)))
def walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k == 'version': continue
            if k not in a or k not in b: out.append((path + '/' + k, a.get(k), b.get(k))); continue
            walk(a[k], b[k], path + '/' + k, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b): out.append((path + '#len', len(a), len(b)))
        for i, (x, y) in enumerate(zip(a, b)): walk(x, y, f'{path}[{i}]', out)
    elif isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        if a != b: out.append((path, a, b))
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if not close(float(a), float(b)): out.append((path, a, b))
    elif isinstance(a, str) and isinstance(b, str):
        if not text_same(a, b): out.append((path, a, b))
    elif a != b: out.append((path, a, b))
def csv_diff(fa, fb, name, out):
    ra = list(csv.reader(open(fa))); rb = list(csv.reader(open(fb)))
    if len(ra) != len(rb) or ra[0] != rb[0]: out.append((name + '#shape', len(ra), len(rb))); return
    cols = len(ra[0]); scale = [0.0] * cols
    def f(x):
        try: return float(x)
        except ValueError: return None
    for r in ra[1:] + rb[1:]:
        for j, x in enumerate(r):
            v = f(x)
            if v is not None and math.isfinite(v): scale[j] = max(scale[j], abs(v))
    for i, (x, y) in enumerate(zip(ra[1:], rb[1:])):
        for j, (p, q) in enumerate(zip(x, y)):
            u, v = f(p), f(q)
            if u is None or v is None:
                if p != q: out.append((f'{name}[{i+1}].{ra[0][j]}', p, q))
            elif not close(u, v, scale[j]) and not (math.isnan(u) and math.isnan(v)):
                out.append((f'{name}[{i+1}].{ra[0][j]}', p, q))
old, new = sys.argv[1], sys.argv[2]
out = []
for root, _, files in os.walk(old):
    for fn in sorted(files):
        fa = os.path.join(root, fn); rel = os.path.relpath(fa, old); fb = os.path.join(new, rel)
        if fn.endswith('.json'):
            walk(json.load(open(fa)), json.load(open(fb)), rel, out)
        elif fn.endswith('.csv'):
            csv_diff(fa, fb, rel, out)
for p, a, b in out: print(f'{p}\n  old: {a}\n  new: {b}')
print(f'{len(out)} differing fields')
sys.exit(1 if out else 0)
