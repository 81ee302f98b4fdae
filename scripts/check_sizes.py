#!/usr/bin/env python3
"""Checks the size rules of ARCHITECTURE.md: no file under src/ above 600 lines, no function
above 100 lines. Functions are found by their `fn` line and brace matching (string and char
literals and line comments skipped), which is enough for rustfmt-formatted code.

    scripts/check_sizes.py            # from anywhere; CI runs it
"""
import os
import re
import sys

MAX_FILE = 600
MAX_FN = 100
FN = re.compile(r'^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)')
STRING = re.compile(r'"([^"\\]|\\.)*"')
CHAR = re.compile(r"'([^'\\]|\\.)'")


def code(line):
    return CHAR.sub("''", STRING.sub('""', line)).split('//')[0]


def functions(lines):
    for i, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        depth, started = 0, False
        for j in range(i, len(lines)):
            s = code(lines[j])
            if not started and s.rstrip().endswith(';'):
                break
            for ch in s:
                if ch == '{':
                    depth, started = depth + 1, True
                elif ch == '}':
                    depth -= 1
            if started and depth <= 0:
                yield m.group(6), i + 1, j - i + 1
                break


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'src')
    bad = []
    for folder, _, files in sorted(os.walk(root)):
        for name in sorted(files):
            if not name.endswith('.rs'):
                continue
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, os.path.join(root, '..'))
            with open(path, encoding='utf-8') as f:
                lines = f.read().split('\n')
            if len(lines) - 1 > MAX_FILE:
                bad.append(f'{rel}: {len(lines) - 1} lines (at most {MAX_FILE})')
            for fn, line, length in functions(lines):
                if length > MAX_FN:
                    bad.append(f'{rel}:{line}: fn {fn} is {length} lines (at most {MAX_FN})')
    for b in bad:
        print(b)
    if bad:
        sys.exit(1)
    print(f'sizes ok: no file above {MAX_FILE} lines, no function above {MAX_FN}')


if __name__ == '__main__':
    main()
