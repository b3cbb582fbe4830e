#!/usr/bin/env python3
"""Runs the C and the C# layout dumpers and fails on any difference.

usage: compare_layout.py <c-dumper> <c#-dumper command...>

Each dumper prints "<struct> <field> <offset> <size>" lines ("(struct)" as the field for the
struct's own size). The sets must be identical and non-empty.
"""
import subprocess
import sys


def run(cmd):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if proc.returncode != 0:
        sys.stderr.write("%s exited with %d\n%s%s" % (" ".join(cmd), proc.returncode, proc.stdout, proc.stderr))
        sys.exit(1)
    lines = [line.strip() for line in proc.stdout.splitlines() if line.strip()]
    for line in lines:
        if len(line.split()) != 4:
            sys.stderr.write("%s: malformed line %r\n" % (cmd[0], line))
            sys.exit(1)
    return lines


def tail_padding(lines):
    """Versioned structs (those starting with a header) must have no implicit tail padding."""
    sizes, ends, first = {}, {}, {}
    for line in lines:
        struct, field, offset, size = line.split()
        if field == "(struct)":
            sizes[struct] = int(size)
            continue
        ends[struct] = max(ends.get(struct, 0), int(offset) + int(size))
        if int(offset) == 0:
            first[struct] = field
    return [(name, ends[name], sizes[name]) for name in sorted(sizes)
            if first.get(name) == "header" and ends.get(name, 0) != sizes[name]]


def main(argv):
    if len(argv) < 3:
        sys.stderr.write(__doc__)
        return 2
    c_lines = run([argv[1]])
    cs_lines = run(argv[2:])
    c_set, cs_set = set(c_lines), set(cs_lines)
    if len(c_set) != len(c_lines) or len(cs_set) != len(cs_lines):
        sys.stderr.write("duplicate lines in a dump\n")
        return 1
    if not c_set:
        sys.stderr.write("the C dumper printed nothing\n")
        return 1
    only_c = sorted(c_set - cs_set)
    only_cs = sorted(cs_set - c_set)
    for line in only_c:
        print("C only:  " + line)
    for line in only_cs:
        print("C# only: " + line)
    structs = sum(1 for line in c_lines if line.split()[1] == "(struct)")
    padded = tail_padding(c_lines)
    for name, end, size in padded:
        print("tail padding: %s ends its last field at byte %d but is %d bytes; add an explicit "
              "reserved field (an older caller's padding would be read as a newer field)" % (name, end, size))
    if padded:
        return 1
    if only_c or only_cs:
        print("layout mismatch: %d line(s) differ" % (len(only_c) + len(only_cs)))
        return 1
    print("%d structs, %d fields: C and C# layouts identical" % (structs, len(c_lines) - structs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
