#!/usr/bin/env python3
"""exported_symbols / exported_symbols_bake / exported_symbols_reference: Opal's libraries
export exactly the C ABI between them and link no graphics library.

usage: check_exports.py --library libopal.so --include-dir include --soname libopal.so.0
                        [--other-library libopal_bake.so]... [--forbid-needed REGEX]
                        [--header H]... [--foreign-header H]...
                        [--nm nm] [--readelf readelf] [--version-script cmake/opal.map]

The C ABI is split between libopal (the runtime), libopal_bake (the bakers) and
libopal_reference (the CPU reference renderers): --other-library names each of the others, and
every function declared OPAL_API in include/opal/*.h must be exported by exactly one of them.
--header H (a file of include/opal/) says that the library exports every function H declares
and nothing else; --foreign-header H that it exports none of them. Fails when
  - the dynamic symbol table defines no symbol, or one that does not start with opal_
    (version-node symbols that a named node in the version script creates are ignored);
  - an exported opal_ symbol is not a function, or is not declared OPAL_API in a public header
    (opal_internal_* symbols, which Opal's libraries use among themselves, excepted);
  - a declared function is exported by no library, or by more than one;
  - a function of a --header is not exported, or a function of no --header is (when --header
    is given); a function of a --foreign-header is exported;
  - a name the version script lists literally (no wildcard) is not exported;
  - NEEDED names libGL, libGLX, libEGL, libOpenGL, libOSMesa or libvulkan (Opal loads them
    through the host's get_proc_address / vkGetInstanceProcAddr), or matches --forbid-needed
    (libopal: no Embree or TBB, whose bakers live in libopal_bake);
  - the SONAME is not the expected one.
"""
import argparse
import glob
import os
import re
import subprocess
import sys

FORBIDDEN_NEEDED = re.compile(r"^lib(GL|GLX|EGL|OpenGL|OSMesa|vulkan)\.so")
FUNCTION_TYPES = {"T", "W", "i"}  # text, weak (functions), GNU indirect function


def run(cmd):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if proc.returncode != 0:
        sys.exit("%s failed (%d):\n%s" % (" ".join(cmd), proc.returncode, proc.stderr))
    return proc.stdout


def header_functions(header):
    names = set()
    with open(header, encoding="utf-8") as f:
        text = f.read()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    text = re.sub(r"^\s*#\s*define[^\n]*(\\\n[^\n]*)*", " ", text, flags=re.M)
    for match in re.finditer(r"\bOPAL_API\b([^;{}()]*?)\b([A-Za-z_][A-Za-z0-9_]*)\s*\(", text):
        names.add(match.group(2))
    return names


def declared_functions(include_dir):
    headers = sorted(glob.glob(os.path.join(include_dir, "opal", "*.h")))
    if not headers:
        sys.exit("no public headers in %s" % os.path.join(include_dir, "opal"))
    return {header: header_functions(header) for header in headers}


def version_nodes(version_script):
    if not version_script:
        return set()
    with open(version_script, encoding="utf-8") as f:
        text = re.sub(r"/\*.*?\*/", " ", f.read(), flags=re.S)
    return set(re.findall(r"([A-Za-z_][A-Za-z0-9_.]*)\s*\{", text))


def literal_globals(version_script):
    """The names a version script's global: section lists without a wildcard."""
    if not version_script:
        return set()
    with open(version_script, encoding="utf-8") as f:
        text = re.sub(r"/\*.*?\*/", " ", f.read(), flags=re.S)
    names = set()
    for section in re.findall(r"global:(.*?)(?:local:|\})", text, flags=re.S):
        names.update(re.findall(r"([A-Za-z_][A-Za-z0-9_]*)\s*;", section))
    return names


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--library", required=True)
    ap.add_argument("--include-dir", required=True)
    ap.add_argument("--soname", required=True)
    ap.add_argument("--nm", default="nm")
    ap.add_argument("--readelf", default="readelf")
    ap.add_argument("--version-script")
    ap.add_argument("--other-library", action="append", default=[])
    ap.add_argument("--header", action="append", default=[])
    ap.add_argument("--foreign-header", action="append", default=[])
    ap.add_argument("--forbid-needed")
    args = ap.parse_args(argv)

    problems = []
    nodes = version_nodes(args.version_script)

    def exports_of(library):
        out = {}
        for line in run([args.nm, "-D", "--defined-only", library]).splitlines():
            fields = line.split()
            if len(fields) < 2:
                continue
            kind, name = fields[-2], fields[-1].split("@")[0]
            if kind == "A":
                continue  # version-node symbols
            out[name] = kind
        return out

    exported = exports_of(args.library)
    others = {library: exports_of(library) for library in args.other_library}
    other = set().union(*others.values())
    if not exported:
        problems.append("the library exports no symbols at all")
    for name, kind in sorted(exported.items()):
        if not name.startswith("opal_"):
            problems.append("exports %s (%s), which is not part of the C ABI" % (name, kind))
        elif kind not in FUNCTION_TYPES:
            problems.append("exports %s as a non-function symbol (%s)" % (name, kind))

    by_header = declared_functions(args.include_dir)
    declared = set().union(*by_header.values())
    if not declared:
        problems.append("no OPAL_API functions found in the headers")
    for name in sorted(declared - set(exported) - other):
        problems.append("%s is declared OPAL_API in the headers but exported by no library" % name)
    for library, names in sorted(others.items()):
        for name in sorted(set(exported) & set(names)):
            problems.append("%s is exported by both %s and %s" % (name, args.library, library))
    for name in sorted(n for n in exported
                       if n.startswith("opal_") and n not in declared and not n.startswith("opal_internal_")):
        problems.append("%s is exported but not declared in any public header" % name)

    def functions_of(header):
        path = os.path.join(args.include_dir, "opal", header)
        if path not in by_header:
            sys.exit("%s is not a public header (%s)" % (header, os.path.join(args.include_dir, "opal")))
        return by_header[path]

    if args.header:
        own = set().union(*(functions_of(h) for h in args.header))
        for name in sorted(own - set(exported)):
            problems.append("%s is declared in %s but not exported" % (name, ", ".join(args.header)))
        for name in sorted(n for n in set(exported) - own if n in declared):
            problems.append("exports %s, which %s does not declare" % (name, ", ".join(args.header)))
    for header in args.foreign_header:
        for name in sorted(functions_of(header) & set(exported)):
            problems.append("exports %s, a function of %s, which belongs to another library" % (name, header))
    for name in sorted(literal_globals(args.version_script) - set(exported)):
        problems.append("the version script lists %s, which the library does not export" % name)

    needed, sonames = [], []
    for line in run([args.readelf, "-d", "-W", args.library]).splitlines():
        m = re.search(r"\((NEEDED|SONAME)\)\s+[^\[]*\[([^\]]+)\]", line)
        if m:
            (needed if m.group(1) == "NEEDED" else sonames).append(m.group(2))
    for lib in needed:
        if FORBIDDEN_NEEDED.match(lib):
            problems.append("links %s: GL and Vulkan must be loaded through the host's loader" % lib)
        if args.forbid_needed and re.search(args.forbid_needed, lib):
            problems.append("links %s, which this library must not need" % lib)
    if sonames != [args.soname]:
        problems.append("SONAME is %s, expected %s" % (sonames or "missing", args.soname))

    print("exported (%d): %s" % (len(exported), " ".join(sorted(exported))))
    print("NEEDED: %s" % " ".join(needed))
    print("SONAME: %s" % " ".join(sonames))
    if problems:
        for p in problems:
            print("FAIL: " + p)
        return 1
    print("OK: %d functions exported, all declared in the headers" % len(exported))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
