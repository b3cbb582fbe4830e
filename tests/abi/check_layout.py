#!/usr/bin/env python3
"""struct_layout_baseline: every public struct of a released version keeps its layout.

usage: check_layout.py --baseline tests/abi/layout-<version>.txt --dump <layout dump program>

The dump program (bindings/csharp/tests/layout_dump.c, generated from today's headers) prints
"<struct> (struct) 0 <sizeof>" and "<struct> <field> <offset> <size>" lines; the baseline holds
the same lines for a released version's headers. A struct may grow only by appending: each
released struct still exists, is at least as large, and each released field has the same
offset and size. Anything else is an ABI break and fails.
"""
import argparse
import subprocess
import sys


def parse(lines):
    structs = {}
    for line in lines:
        parts = line.split()
        if len(parts) < 4:
            continue
        name, size = parts[0], int(parts[-1])
        offset = int(parts[-2])
        field = " ".join(parts[1:-2])
        entry = structs.setdefault(name, {"size": None, "fields": {}})
        if field == "(struct)":
            entry["size"] = size
        else:
            entry["fields"][field] = (offset, size)
    return structs


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline", required=True)
    ap.add_argument("--dump", required=True)
    args = ap.parse_args(argv)
    with open(args.baseline) as f:
        baseline = parse(f.read().splitlines())
    current = parse(subprocess.run([args.dump], check=True, capture_output=True, text=True).stdout.splitlines())
    problems = []
    fields = 0
    for name, old in sorted(baseline.items()):
        new = current.get(name)
        if new is None:
            problems.append("%s: removed" % name)
            continue
        if new["size"] < old["size"]:
            problems.append("%s: %d bytes, smaller than the released %d" % (name, new["size"], old["size"]))
        for field, (offset, size) in sorted(old["fields"].items()):
            fields += 1
            got = new["fields"].get(field)
            if got is None:
                problems.append("%s.%s: removed or renamed" % (name, field))
            elif got != (offset, size):
                problems.append("%s.%s: offset %d size %d, released at offset %d size %d"
                                % (name, field, got[0], got[1], offset, size))
        for field, (offset, _) in sorted(new["fields"].items()):
            if field not in old["fields"] and offset < old["size"]:
                problems.append("%s.%s: a new field at offset %d, inside the released %d bytes (append only)"
                                % (name, field, offset, old["size"]))
    for p in problems:
        print("FAIL: " + p)
    print("%d released structs, %d released fields checked" % (len(baseline), fields))
    if problems:
        print("0 passed, %d failed" % len(problems))
        return 1
    print("%d passed, 0 failed" % (len(baseline)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
