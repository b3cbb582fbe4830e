#!/usr/bin/env python3
"""headers_c99 / headers_cxx17: every public header compiles warning-free as C99 and C++17.

usage: check_headers.py --lang c|c++ --compiler CC [--compiler CC2] --include-dir include
                        [-I dir]... --work-dir DIR [--flags "..."] [--included-by-none H]...

For each compiler it compiles (with -Werror) one translation unit per header in
include/opal/*.h, that includes only that header (headers must be self-contained), and one that
includes them all and uses the version macros. Any diagnostic fails the test. A header named by
--included-by-none (one of another library than libopal's, e.g. opal_particles_reference.h)
must not be included by any other public header.
"""
import argparse
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys

BASE_FLAGS = {
    "c": ["-x", "c", "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-Wstrict-prototypes"],
    "c++": ["-x", "c++", "-std=c++17", "-Wall", "-Wextra", "-pedantic", "-Werror"],
}


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--lang", choices=sorted(BASE_FLAGS), required=True)
    ap.add_argument("--compiler", action="append", required=True)
    ap.add_argument("--include-dir", required=True)
    ap.add_argument("-I", dest="includes", action="append", default=[])
    ap.add_argument("--work-dir", required=True)
    ap.add_argument("--flags", default="", help="extra flags, shell-quoted")
    ap.add_argument("--included-by-none", action="append", default=[])
    args = ap.parse_args(argv)

    headers = sorted(os.path.basename(h) for h in glob.glob(os.path.join(args.include_dir, "opal", "*.h")))
    if not headers:
        print("FAIL: no headers in %s" % os.path.join(args.include_dir, "opal"))
        return 1
    failures = 0
    for alone in args.included_by_none:
        if alone not in headers:
            print("FAIL: --included-by-none %s is not a public header" % alone)
            failures += 1
        include = re.compile(r'^\s*#\s*include\s*[<"](?:opal/)?%s[>"]' % re.escape(alone), re.M)
        for header in headers:
            with open(os.path.join(args.include_dir, "opal", header), encoding="utf-8") as f:
                if header != alone and include.search(f.read()):
                    print("FAIL: %s includes %s, which no other public header may include" % (header, alone))
                    failures += 1
    ext = "c" if args.lang == "c" else "cpp"
    if os.path.isdir(args.work_dir):
        shutil.rmtree(args.work_dir)
    os.makedirs(args.work_dir)

    units = []
    for header in headers:
        path = os.path.join(args.work_dir, "only_%s.%s" % (os.path.splitext(header)[0], ext))
        with open(path, "w") as f:
            f.write('#include "opal/%s"\n' % header)
            f.write("int opal_header_check_anchor(void);\n")
        units.append(path)
    path = os.path.join(args.work_dir, "all_headers.%s" % ext)
    with open(path, "w") as f:
        for header in headers:
            f.write('#include "opal/%s"\n' % header)
        f.write("#include \"opal/opal.h\" /* include guards */\n")
        f.write("unsigned opal_header_check_version(void);\n")
        f.write("unsigned opal_header_check_version(void)\n{\n")
        f.write("    return OPAL_HEADER_VERSION + OPAL_VERSION_GET_MAJOR(OPAL_HEADER_VERSION) +\n")
        f.write("           OPAL_VERSION_GET_MINOR(OPAL_HEADER_VERSION) + OPAL_VERSION_GET_PATCH(OPAL_HEADER_VERSION);\n")
        f.write("}\n")
    units.append(path)

    flags = BASE_FLAGS[args.lang] + ["-I" + args.include_dir] + ["-I" + i for i in args.includes]
    flags += shlex.split(args.flags)
    for compiler in args.compiler:
        for unit in units:
            cmd = shlex.split(compiler) + flags + ["-c", unit, "-o", unit + ".o"]
            proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
            status = "ok" if proc.returncode == 0 and not proc.stdout.strip() else "FAIL"
            print("%-4s %s %s" % (status, os.path.basename(compiler.split()[0]), os.path.basename(unit)))
            if status != "ok":
                failures += 1
                print("  " + " ".join(shlex.quote(c) for c in cmd))
                print(proc.stdout)
    print("%d translation units, %d compiler(s), %d failed" % (len(units), len(args.compiler), failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
