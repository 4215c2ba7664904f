#!/usr/bin/env python3
"""Lists the functions of src/, sim/ and tools/ longer than a limit (default 100 lines), from
a function's signature to its closing brace, longest first: the check behind "no function over
~100 lines without a reason written beside it" (docs/results/log.md, 2026-12-21).

    scripts/function_lengths.py [LIMIT]
"""
import glob
import re
import sys

KEYWORDS = ('namespace', 'struct', 'class', 'enum', 'using', 'template', '#', '//',
            'static_assert', '}', 'constexpr', 'inline constexpr', 'const ')


def functions(path):
    lines = open(path, encoding='utf-8').read().split('\n')
    i = 0
    while i < len(lines):
        line = lines[i]
        if re.match(r'^[A-Za-z]', line) and not line.startswith(KEYWORDS) and '(' in line:
            k = i
            while (k < len(lines) and k < i + 8 and not lines[k].rstrip().endswith('{')
                   and not lines[k].rstrip().endswith(';')):
                k += 1
            if k < len(lines) and lines[k].rstrip().endswith('{') and '=' not in line.split('(')[0]:
                depth, j = 0, k
                while j < len(lines):
                    depth += lines[j].count('{') - lines[j].count('}')
                    if depth == 0:
                        break
                    j += 1
                name = re.search(r'([\w:~]+)\(', line)
                yield j - i + 1, name.group(1) if name else line[:40], i + 1
                i = j
        i += 1


def main():
    limit = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    rows = []
    for pattern in ('src/**/*.cpp', 'sim/**/*.cpp', 'tools/**/*.cpp'):
        for path in glob.glob(pattern, recursive=True):
            rows += [(n, path, name, line) for n, name, line in functions(path)]
    long_ones = sorted((r for r in rows if r[0] > limit), reverse=True)
    for n, path, name, line in long_ones:
        print(f'{n:5d}  {path}:{line}  {name}')
    print(f'{len(long_ones)} function(s) over {limit} lines')
    return 0


if __name__ == '__main__':
    sys.exit(main())
