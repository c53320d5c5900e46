#!/usr/bin/env python3
"""No function in product code is longer than 80 lines (generated code aside): every .h and .cpp
outside tests/, bench/ and */generated/. A brace-matching count with comments, strings and raw strings
blanked out; a body opened at namespace or class scope whose head has a parameter list is a function
(lambdas inside count with their function). Exit 1 naming each function over the limit."""
import re
import sys

from tree import root_from_args, sources, verdict

ROOT = root_from_args()
LIMIT = 80
FOLDERS = ("core", "daemon", "drivers", "sim", "hw", "cli", "tools")


def blank(src: str) -> str:
    out, i, n = [], 0, len(src)
    while i < n:
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
            continue
        if src.startswith("/*", i):
            j = src.find("*/", i + 2)
            out.append("\n" * src[i:j + 2].count("\n"))
            i = j + 2
            continue
        m = re.match(r'R"([^(]*)\(', src[i:i + 20])
        if m:
            end = ")" + m.group(1) + '"'
            j = src.find(end, i + len(m.group(0)))
            out.append('""' + "\n" * src[i:j + len(end)].count("\n"))
            i = j + len(end)
            continue
        c = src[i]
        if c == '"' or (c == "'" and not (i > 0 and src[i - 1].isalnum())):
            j = i + 1
            while j < n and src[j] != c:
                j += 2 if src[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        out.append(c)
        i += 1
    return "".join(out)


SCOPE = re.compile(r"^(template\s*<.*>\s*)?(namespace|class|struct|enum|union|extern)\b")


def functions(text: str):
    s = blank(text)
    stack, head, line = [], 0, 1
    for i, c in enumerate(s):
        if c == "\n":
            line += 1
        elif c == "{":
            h = " ".join(s[head:i].split())
            if any(k == "func" for k, _, _ in stack):
                kind = "inner"
            elif SCOPE.match(h) or h.endswith("=") or not h or "(" not in h:
                kind = "scope"
            else:
                kind = "func"
            stack.append((kind, line, h[-70:]))
            head = i + 1
        elif c == "}":
            if stack:
                kind, start, h = stack.pop()
                if kind == "func":
                    yield line - start + 1, start, h
            head = i + 1
        elif c == ";":
            head = i + 1


def main() -> int:
    long_ones, files = [], 0
    for path in sources(ROOT, FOLDERS):
        if "generated" in path.parts:
            continue
        files += 1
        for length, start, head in functions(path.read_text(encoding="utf-8")):
            if length > LIMIT:
                long_ones.append(f"{path.relative_to(ROOT)}:{start}: {length} lines: {head}")
    return verdict(ROOT, files, long_ones, f"functions over {LIMIT} lines")


if __name__ == "__main__":
    sys.exit(main())
