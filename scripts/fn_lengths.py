#!/usr/bin/env python3
"""Rust functions longer than a limit and files longer than a limit.

Usage: fn_lengths.py [--fn N] [--file N] PATH...   (defaults 120 and 500 lines)
A function runs from its `fn` line to the line of its matching closing brace (comments and
string literals are blanked first so their braces do not count). Test files are included
when named; `#[cfg(test)]` blocks inside a file count towards the file's length only.
"""
import os
import re
import sys


def blank(text):
    def keep_newlines(m):
        return re.sub(r"[^\n]", " ", m.group(0))

    text = re.sub(r"/\*.*?\*/", keep_newlines, text, flags=re.S)
    text = re.sub(r"//[^\n]*", keep_newlines, text)
    text = re.sub(r'"(?:\\.|[^"\\])*"', keep_newlines, text, flags=re.S)
    text = re.sub(r"'(?:\\.|[^'\\])'", "' '", text)
    return text


def functions(path):
    src = blank(open(path, encoding="utf-8").read())
    for m in re.finditer(r"\bfn\s+(\w+)[^;{]*\{", src):
        depth, j = 1, m.end()
        while j < len(src) and depth:
            depth += {"{": 1, "}": -1}.get(src[j], 0)
            j += 1
        a = src.count("\n", 0, m.start()) + 1
        b = src.count("\n", 0, j) + 1
        yield m.group(1), a, b - a + 1


def main(argv):
    fn_max, file_max, paths = 120, 500, []
    it = iter(argv)
    for a in it:
        if a == "--fn":
            fn_max = int(next(it))
        elif a == "--file":
            file_max = int(next(it))
        else:
            paths.append(a)
    files = []
    for p in paths:
        if os.path.isdir(p):
            for d, _, fs in os.walk(p):
                files.extend(os.path.join(d, f) for f in fs if f.endswith(".rs"))
        else:
            files.append(p)
    long_fns, long_files = [], []
    for f in sorted(files):
        n = sum(1 for _ in open(f, encoding="utf-8"))
        if n > file_max:
            long_files.append((f, n))
        for name, line, length in functions(f):
            if length > fn_max:
                long_fns.append((f, line, name, length))
    for f, line, name, length in long_fns:
        print(f"fn   {f}:{line} {name} {length} lines")
    for f, n in long_files:
        print(f"file {f} {n} lines")
    print(f"{len(long_fns)} functions over {fn_max} lines, {len(long_files)} files over {file_max} lines")


if __name__ == "__main__":
    main(sys.argv[1:])
