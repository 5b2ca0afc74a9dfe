#!/usr/bin/env python3
"""The layering rule of src/: a folder includes only itself and the folders below it, in the order
src/CMakeLists.txt lists them (SIEVEDEM_LAYERS; cli/ on top). Prints each include that goes up
or sideways and exits 1 when there is one. A folder's subfolders (integrate/cvode/) are part of it."""
import os
import re
import sys

src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', '..', 'src')
cmake = open(os.path.join(src, 'CMakeLists.txt')).read()
layers = re.search(r'set\(SIEVEDEM_LAYERS([^)]*)\)', cmake).group(1).split() + ['cli']
rank = {name: k for k, name in enumerate(layers)}
bad = []
for folder in sorted(os.listdir(src)):
    path = os.path.join(src, folder)
    if not os.path.isdir(path):
        continue
    if folder not in rank:
        bad.append(f'src/{folder}/: not in SIEVEDEM_LAYERS')
        continue
    files = sorted(os.path.relpath(os.path.join(root, name), path)
                   for root, _, names in os.walk(path) for name in names)
    for name in files:
        if not name.endswith(('.hpp', '.cpp')):
            continue
        for n, line in enumerate(open(os.path.join(path, name)), 1):
            m = re.match(r'\s*#include "([a-z_]+)/', line)
            if m and m.group(1) in rank and rank[m.group(1)] > rank[folder]:
                bad.append(f'src/{folder}/{name}:{n}: includes {m.group(1)}/ (above {folder}/)')
for b in bad:
    print(b)
print(f'{len(bad)} include(s) against the layering' if bad else 'layering holds')
sys.exit(1 if bad else 0)
