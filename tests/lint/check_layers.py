#!/usr/bin/env python3
"""Checks the layering of the C sources: which directory may include which,
and that no two modules include each other, directly or round a loop.

Usage: python3 tests/lint/check_layers.py [ROOT]

The layers, from the bottom (docs/hacking.md):
    core/    the physics: includes nothing but core/
    api/     JSON <-> core: core/ and api/
    cli/     the command line: core/ and api/
    server/  HTTP: core/, api/, server/ and the embedded files (web/assets.h)
    web/     the embedded files' table: nothing of the project
A module is a .c file with its .h (api/render.c and api/render.h are
api/render; a private header X_impl.h belongs to module X, and the files
that include it are X's parts); an include of another module is an edge, and the graph of
modules must have no cycle.  Prints each violation and exits 1 if any."""
import os
import re
import sys

ALLOWED = {
    'core': {'core'},
    'api': {'core', 'api'},
    'cli': {'core', 'api'},
    'server': {'core', 'api', 'server', 'web'},
    'web': {'web'},
    'mpi': {'core', 'api'},
}
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)


def module_of(stem):
    """api/sweep_impl -> api/sweep: a private header is its module's."""
    return stem[:-len('_impl')] if stem.endswith('_impl') else stem


def modules(root):
    """{module: [(file, line number, included module)]} of every source."""
    graph = {}
    for layer in ALLOWED:
        d = os.path.join(root, layer)
        if not os.path.isdir(d):
            continue
        for name in sorted(os.listdir(d)):
            if not name.endswith(('.c', '.h')):
                continue
            path = os.path.join(layer, name)
            mod = module_of(path[:-2])
            text = open(os.path.join(root, path), encoding='utf-8', errors='replace').read()
            edges = graph.setdefault(mod, [])
            for m in INCLUDE.finditer(text):
                inc = m.group(1)
                if '/' not in inc:  # "x.h" beside the file
                    inc = layer + '/' + inc
                line = text.count('\n', 0, m.start()) + 1
                edges.append((path, line, module_of(os.path.splitext(inc)[0])))
    return graph


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else '.'
    graph = modules(root)
    bad = []
    for mod, edges in graph.items():
        layer = mod.split('/')[0]
        for path, line, inc in edges:
            target = inc.split('/')[0]
            if target not in ALLOWED[layer]:
                bad.append(f'{path}:{line}: {layer}/ must not include {inc} '
                           f'({layer}/ may include {", ".join(sorted(ALLOWED[layer]))})')
    # Cycles: depth-first search over modules, reporting each back edge once.
    state, stack = {}, []

    def visit(mod):
        state[mod] = 1
        stack.append(mod)
        for path, line, inc in graph.get(mod, []):
            if inc == mod or inc not in graph:
                continue
            if state.get(inc) == 1:
                loop = stack[stack.index(inc):] + [inc]
                bad.append(f'{path}:{line}: include cycle: {" -> ".join(loop)}')
            elif inc not in state:
                visit(inc)
        stack.pop()
        state[mod] = 2

    for mod in sorted(graph):
        if mod not in state:
            visit(mod)
    for b in bad:
        print(b)
    print(f'layers: {len(graph)} modules, {sum(len(e) for e in graph.values())} includes, '
          f'{len(bad)} violation(s)')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
