#!/usr/bin/env python3
"""Fails when a function in the back-end modules is longer than the limit (issue #13: "no
function in src/pipeline/, src/lift/ or src/detect/ longer than about 80 lines").

A function is a top-level or class-member body: a line ending in `{` whose brace depth (ignoring
namespaces, classes, structs and enums) starts at zero; its length is counted from that line
to the matching `}`. Lambdas and nested blocks count towards the enclosing function. Strings,
character literals and comments are skipped when counting braces.

  scripts/check_function_length.py [ROOT] [--limit N] [--modules pipeline,lift,detect,alerts]
"""
import argparse
import pathlib
import re
import sys

SCOPE = re.compile(r'^\s*(namespace\b|(template\s*<.*>\s*)?(class|struct|union|enum)\b|extern\s+"C")')


def strip(line, in_comment):
    """The line without comments, strings and char literals; and whether a /* */ is still open."""
    out, i = [], 0
    while i < len(line):
        if in_comment:
            j = line.find('*/', i)
            if j < 0:
                return ''.join(out), True
            i, in_comment = j + 2, False
        elif line.startswith('//', i):
            break
        elif line.startswith('/*', i):
            in_comment, i = True, i + 2
        elif line[i] in '"\'':
            q, i = line[i], i + 1
            while i < len(line) and line[i] != q:
                i += 2 if line[i] == '\\' else 1
            i += 1
        else:
            out.append(line[i])
            i += 1
    return ''.join(out), in_comment


def functions(path):
    """(name line, first line number, length) of every function body in the file."""
    stack = []  # entries: ('scope' | 'function' | 'block', start line, header)
    in_comment = False
    pending = ''
    for number, raw in enumerate(path.read_text(errors='replace').splitlines(), 1):
        code, in_comment = strip(raw, in_comment)
        if not code.strip():
            continue
        if not code.lstrip().startswith('#'):
            pending = (pending + ' ' + code.strip())[-400:]
        for ch in code:
            if ch == '{':
                inside_function = any(kind == 'function' for kind, _, _ in stack)
                header = pending.strip()
                if inside_function:
                    kind = 'block'
                elif SCOPE.match(header) or re.search(r'\b(namespace|class|struct|enum|union)\b[^()]*$', header):
                    kind = 'scope'
                elif re.search(r'\)\s*(const|noexcept|override|final|->[^{]*|:[^{]*)*\s*\{?$', header.rstrip('{ ')) or ')' in header:
                    kind = 'function'
                else:
                    kind = 'scope'  # an initializer list of a static table, an extern block
                stack.append((kind, number, header))
                pending = ''
            elif ch == '}':
                if stack:
                    kind, start, header = stack.pop()
                    if kind == 'function':
                        yield header[:120], start, number - start + 1
                pending = ''
            elif ch == ';' and not any(k == 'function' for k, _, _ in stack):
                pending = ''


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('root', nargs='?', default=str(pathlib.Path(__file__).resolve().parent.parent))
    ap.add_argument('--limit', type=int, default=80)
    ap.add_argument('--modules', default='pipeline,lift,detect,alerts')
    args = ap.parse_args()
    root = pathlib.Path(args.root)
    too_long = []
    for module in args.modules.split(','):
        for path in sorted((root / 'src' / module).glob('*.cpp')) + sorted((root / 'src' / module).glob('*.hpp')):
            for header, start, length in functions(path):
                if length > args.limit:
                    too_long.append(f'{path.relative_to(root)}:{start}: {length} lines (limit {args.limit}): {header}')
    for line in too_long:
        print(line, file=sys.stderr)
    if too_long:
        print(f'check_function_length: {len(too_long)} function(s) too long', file=sys.stderr)
        return 1
    print(f'check_function_length: every function in src/{{{args.modules}}} is at most {args.limit} lines')
    return 0


if __name__ == '__main__':
    sys.exit(main())
