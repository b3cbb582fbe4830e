#!/usr/bin/env python3
"""id_ranges: every public header keeps its structure types and message ids inside its own range.

usage: check_ranges.py --include-dir include

opal.h ("identifier ranges") shares the 32-bit structure types and message ids out among the
public headers: the header whose OPAL_<NAME>_ID_OWNER is k declares its structure types (enums
named *_structure_type) in [k * 100, (k + 1) * 100) and its message ids (enums named
*_message_id) in [k * 1000, (k + 1) * 1000). This check reads every include/opal/*.h and fails
when a header declares such an enum without an owner number, when two headers claim one owner
number, when a value lies outside its header's range, or when two names share a value.
"""
import argparse
import glob
import os
import re
import sys

OWNER = re.compile(r"^#define\s+(OPAL_\w*ID_OWNER)\s+(\d+)\s*$", re.M)
ENUM = re.compile(r"typedef\s+enum\s+(\w+)\s*\{(.*?)\}\s*(\w+)\s*;", re.S)
ENUMERATOR = re.compile(r"^\s*(OPAL_\w+)\s*=\s*(0x[0-9A-Fa-f]+|\d+)\s*,", re.M)
RANGES = {"structure_type": ("OPAL_STRUCTURE_TYPE_RANGE_SIZE", 100), "message_id": ("OPAL_MESSAGE_ID_RANGE_SIZE", 1000)}


def strip_comments(text):
    return re.sub(r"/\*.*?\*/", "", text, flags=re.S)


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--include-dir", required=True)
    args = ap.parse_args(argv)
    headers = sorted(glob.glob(os.path.join(args.include_dir, "opal", "*.h")))
    if not headers:
        print("FAIL: no headers in %s" % os.path.join(args.include_dir, "opal"))
        return 1
    failures = []
    owners = {}
    seen = {kind: {} for kind in RANGES}
    core = strip_comments(open(os.path.join(args.include_dir, "opal", "opal.h")).read())
    for kind, (macro, size) in RANGES.items():
        m = re.search(r"#define\s+%s\s+(\d+)" % macro, core)
        if not m or int(m.group(1)) != size:
            failures.append("opal.h: %s is not %d" % (macro, size))
    checked = 0
    for path in headers:
        name = os.path.basename(path)
        text = strip_comments(open(path).read())
        owner_macros = OWNER.findall(text)
        enums = [(tag, body) for tag, body, typedef in ENUM.findall(text)
                 if any(tag.endswith(kind) for kind in RANGES)]
        if not enums:
            continue
        if len(owner_macros) != 1:
            failures.append("%s declares %s but %d OPAL_*_ID_OWNER macros" %
                            (name, ", ".join(t for t, _ in enums), len(owner_macros)))
            continue
        macro, owner = owner_macros[0][0], int(owner_macros[0][1])
        if owner in owners:
            failures.append("%s and %s both claim owner number %d" % (owners[owner], name, owner))
        owners[owner] = name
        for tag, body in enums:
            kind = next(k for k in RANGES if tag.endswith(k))
            size = RANGES[kind][1]
            low, high = owner * size, (owner + 1) * size
            for enumerator, value in ENUMERATOR.findall(body):
                value = int(value, 0)
                if enumerator.endswith("_MAX_ENUM"):
                    continue
                checked += 1
                if not low <= value < high:
                    failures.append("%s: %s = %d lies outside %s's range %d..%d (owner %d)" %
                                    (name, enumerator, value, name, low, high - 1, owner))
                if value in seen[kind]:
                    failures.append("%s: %s = %d repeats %s" % (name, enumerator, value, seen[kind][value]))
                seen[kind][value] = enumerator
        print("ok   %-20s owner %d (%s)" % (name, owner, ", ".join(t for t, _ in enums)))
    for failure in failures:
        print("FAIL " + failure)
    print("%d identifiers in %d headers checked, %d failures" % (checked, len(owners), len(failures)))
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
