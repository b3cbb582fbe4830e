#!/usr/bin/env python3
"""message_ids_used: every message id a public header declares is raised by the code and
asserted by a test.

usage: check_message_ids.py --source-dir DIR

Reads the enums named *_message_id in include/opal/*.h. Each enumerator (except *_MAX_ENUM and
OPAL_MESSAGE_NONE) must appear in the library's sources (src/, backends/) and in at least one
test (tests/, tools/cts/; the frozen ABI headers do not count): an id nothing raises is dead
weight in the manual, and an id no test matches is a failure nobody checked. Prints the ids that
break either rule. UNTESTABLE lists the few ids exempt from the second rule, with why; RETIRED
the ids kept for source compatibility that the code must no longer raise.
"""
import argparse
import glob
import os
import re
import sys

ENUM = re.compile(r"typedef\s+enum\s+(\w+_message_id)\s*\{(.*?)\}\s*\w+\s*;", re.S)
ENUMERATOR = re.compile(r"^\s*(OPAL_\w+)\s*=", re.M)
SOURCE_EXTENSIONS = (".c", ".cpp", ".h", ".hpp", ".inl")

# Ids raised by the code that no test can provoke on the software devices the tests run on
# (llvmpipe / OSMesa, lavapipe). Each needs its reason; nothing else belongs here.
UNTESTABLE = {
    # VK_ERROR_DEVICE_LOST and GL_CONTEXT_LOST: lavapipe and llvmpipe never lose their device,
    # and no API call makes them (a lost device needs a GPU reset or a driver crash).
    "OPAL_MESSAGE_DEVICE_LOST": "no software device can be made to lose itself",
}

# Ids kept in the headers so that code naming them still compiles, but never raised again: the
# catch-all INVALID_VALUE gave way to one id per failure. The check fails if code raises one.
RETIRED = {
    "OPAL_MESSAGE_INVALID_VALUE",
}


def read_tree(roots, skip):
    text = []
    for root in roots:
        for path in glob.glob(os.path.join(root, "**", "*"), recursive=True):
            if not path.endswith(SOURCE_EXTENSIONS) or any(s in path for s in skip):
                continue
            with open(path, errors="replace") as f:
                text.append(f.read())
    return "\n".join(text)


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--source-dir", required=True)
    args = ap.parse_args(argv)
    root = args.source_dir
    ids = []
    for header in sorted(glob.glob(os.path.join(root, "include", "opal", "*.h"))):
        text = re.sub(r"/\*.*?\*/", "", open(header).read(), flags=re.S)
        for name, body in ENUM.findall(text):
            for e in ENUMERATOR.findall(body):
                if not e.endswith("_MAX_ENUM") and e != "OPAL_MESSAGE_NONE":
                    ids.append((os.path.basename(header), e))
    code = read_tree([os.path.join(root, "src"), os.path.join(root, "backends")], [])
    tests = read_tree([os.path.join(root, "tests"), os.path.join(root, "tools", "cts")], [os.sep + "frozen" + os.sep])
    failures = 0
    for header, e in ids:
        word = re.compile(r"\b%s\b" % e)
        raised, tested = bool(word.search(code)), bool(word.search(tests)) or e in UNTESTABLE
        if e in RETIRED:
            if raised:
                failures += 1
                print("FAIL %s %s: retired, but the code still raises it" % (header, e))
            continue
        if not raised or not tested:
            failures += 1
            print("FAIL %s %s: %s" % (header, e, "never raised" if not raised else "asserted by no test"))
    print("%d message ids, %d not raised or not tested" % (len(ids), failures))
    return 1 if failures or not ids else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
