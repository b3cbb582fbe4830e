#!/usr/bin/env python3
"""packaging_consumer: install the build tree into a temporary prefix and build
examples/consumer against it out of tree, once with find_package(Opal) and once with pkg-config.
Two programs each time: consumer (the runtime only, Opal::opal / opal) must print exactly "OK"
and load libopal, and no other Opal library, from the prefix; reference_consumer
(Opal::reference / opal-reference) must print "OK" and load libopal_reference and libopal from
the prefix.

usage: packaging_consumer.py --build-dir B --source-dir S --work-dir W --libdir lib
                             --version 0.1.0 --soname libopal.so.0
                             --reference-soname libopal_reference.so.0 --generator G
                             [--make-program M] [--c-compiler CC] [--config CFG] [--cmake cmake]
"""
import argparse
import os
import shutil
import subprocess
import sys


class Failure(Exception):
    pass


def run(cmd, env=None, cwd=None):
    print("+ " + " ".join(cmd), flush=True)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                          env=env, cwd=cwd)
    if proc.returncode != 0:
        print(proc.stdout)
        raise Failure("%s exited with %d" % (cmd[0], proc.returncode))
    return proc.stdout


def expect_file(path):
    if not os.path.isfile(path):
        raise Failure("not installed: %s" % path)


def run_consumer(binary, prefix_libdir, expected_libs):
    """Runs binary, which must print "OK" and load exactly expected_libs (paths in the prefix)
    of Opal's libraries."""
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = prefix_libdir
    out = run([binary], env=env)
    if out != "OK\n":
        raise Failure("%s printed %r, expected 'OK\\n'" % (binary, out))
    if shutil.which("ldd"):
        trace = run(["ldd", binary], env=env)
        loaded = sorted(os.path.realpath(l.split("=>")[1].split("(")[0].strip())
                        for l in trace.splitlines() if "libopal" in l and "=>" in l)
        if loaded != sorted(os.path.realpath(lib) for lib in expected_libs):
            raise Failure("%s does not load exactly %s from the prefix:\n%s"
                          % (binary, ", ".join(os.path.basename(lib) for lib in expected_libs), trace))
    print("%s: OK" % binary)


def main(argv):
    ap = argparse.ArgumentParser()
    for name in ("build-dir", "source-dir", "work-dir", "libdir", "version", "soname", "reference-soname",
                 "generator"):
        ap.add_argument("--" + name, required=True)
    ap.add_argument("--make-program")
    ap.add_argument("--c-compiler")
    ap.add_argument("--config")
    ap.add_argument("--cmake", default="cmake")
    args = ap.parse_args(argv)

    work = os.path.abspath(args.work_dir)
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    prefix = os.path.join(work, "prefix")
    libdir = args.libdir if os.path.isabs(args.libdir) else os.path.join(prefix, args.libdir)
    consumer_src = os.path.join(args.source_dir, "examples", "consumer")

    # The SDK's two components only: what a consumer gets from split runtime/dev packages, and
    # independent of other install rules of the project (tools, data).
    for component in ("Opal_Runtime", "Opal_Development"):
        install = [args.cmake, "--install", args.build_dir, "--prefix", prefix, "--component", component]
        if args.config:
            install += ["--config", args.config]
        run(install)

    installed_lib = os.path.join(libdir, args.soname)
    installed_reference = os.path.join(libdir, args.reference_soname)
    for path in (os.path.join(prefix, "include", "opal", "opal.h"),
                 os.path.join(prefix, "include", "opal", "opal_gl.h"),
                 os.path.join(prefix, "include", "opal", "opal_vulkan.h"),
                 os.path.join(prefix, "include", "opal", "opal_particles_reference.h"),
                 installed_lib,
                 os.path.join(libdir, "libopal.so"),
                 os.path.join(libdir, "cmake", "Opal", "OpalConfig.cmake"),
                 os.path.join(libdir, "cmake", "Opal", "OpalConfigVersion.cmake"),
                 os.path.join(libdir, "cmake", "Opal", "OpalTargets.cmake"),
                 os.path.join(libdir, "pkgconfig", "opal.pc"),
                 os.path.join(libdir, "libopal_bake.so"),
                 os.path.join(libdir, "pkgconfig", "opal-bake.pc"),
                 installed_reference,
                 os.path.join(libdir, "libopal_reference.so"),
                 os.path.join(libdir, "pkgconfig", "opal-reference.pc")):
        expect_file(path)
    # The runtime a game ships carries no baker: no Embree, no TBB; nor does libopal_reference.
    for lib, home in ((installed_lib, "the bakers belong in libopal_bake"),
                      (installed_reference, "only the bakers (libopal_bake) may")):
        needed = run(["readelf", "-d", "-W", lib])
        for forbidden in ("embree", "tbb"):
            if forbidden in needed:
                raise Failure("the installed %s needs %s; %s" % (os.path.basename(lib), forbidden, home))
    for lib, link in ((installed_lib, "libopal.so"), (installed_reference, "libopal_reference.so")):
        if not os.path.islink(lib) or not os.path.islink(os.path.join(libdir, link)):
            raise Failure("%s and %s must be symlinks to the versioned library" % (link, os.path.basename(lib)))
    runtime_libs = [installed_lib]
    reference_libs = [installed_lib, installed_reference]

    configure_common = ["-G", args.generator, "-DCMAKE_BUILD_TYPE=Release"]
    if args.make_program:
        configure_common.append("-DCMAKE_MAKE_PROGRAM=" + args.make_program)
    if args.c_compiler:
        configure_common.append("-DCMAKE_C_COMPILER=" + args.c_compiler)

    # 1. find_package(Opal 0.1 REQUIRED) + Opal::opal.
    cmake_build = os.path.join(work, "cmake-build")
    env = dict(os.environ)
    env.pop("PKG_CONFIG_PATH", None)
    run([args.cmake, "-S", consumer_src, "-B", cmake_build, "-DCMAKE_PREFIX_PATH=" + prefix] + configure_common,
        env=env)
    run([args.cmake, "--build", cmake_build], env=env)
    run_consumer(os.path.join(cmake_build, "consumer"), libdir, runtime_libs)
    run_consumer(os.path.join(cmake_build, "reference_consumer"), libdir, reference_libs)

    # Version compatibility: SameMajorVersion accepts 0.0 and this version, rejects 1.0 and the
    # next minor version.
    major, minor = (int(x) for x in args.version.split(".")[:2])
    newer = "%d.%d" % (major, minor + 1)
    probe = os.path.join(work, "version-probe")
    os.makedirs(probe)
    with open(os.path.join(probe, "CMakeLists.txt"), "w") as f:
        f.write("cmake_minimum_required(VERSION 3.20)\nproject(opal_version_probe LANGUAGES C)\n"
                "find_package(Opal 1.0 QUIET)\n"
                "if(Opal_FOUND)\n  message(FATAL_ERROR \"find_package(Opal 1.0) accepted ${Opal_VERSION}\")\nendif()\n"
                "find_package(Opal %s QUIET)\n"
                "if(Opal_FOUND)\n  message(FATAL_ERROR \"find_package(Opal %s) accepted ${Opal_VERSION}\")\nendif()\n"
                "find_package(Opal 0.0 REQUIRED)\n"
                "if(NOT Opal_VERSION STREQUAL \"%s\")\n  message(FATAL_ERROR \"Opal_VERSION is ${Opal_VERSION}\")\nendif()\n"
                "if(NOT TARGET Opal::opal OR NOT TARGET Opal::bake OR NOT TARGET Opal::reference\n"
                "   OR NOT EXISTS \"${Opal_INCLUDE_DIR}/opal/opal.h\")\n"
                "  message(FATAL_ERROR \"Opal::opal, Opal::bake, Opal::reference or Opal_INCLUDE_DIR missing\")\n"
                "endif()\n"
                % (newer, newer, args.version))
    run([args.cmake, "-S", probe, "-B", os.path.join(probe, "build"), "-DCMAKE_PREFIX_PATH=" + prefix]
        + configure_common, env=env)

    # 2. pkg-config only.
    pc_env = dict(os.environ)
    pc_env["PKG_CONFIG_PATH"] = os.path.join(libdir, "pkgconfig")
    modversion = run(["pkg-config", "--modversion", "opal"], env=pc_env).strip()
    if modversion != args.version:
        raise Failure("pkg-config --modversion opal gives %s, expected %s" % (modversion, args.version))
    bake_libs = run(["pkg-config", "--libs", "opal-bake"], env=pc_env)
    if "-lopal_bake" not in bake_libs or "-lopal" not in bake_libs.replace("-lopal_bake", ""):
        raise Failure("pkg-config --libs opal-bake gives %s; expected -lopal_bake and -lopal" % bake_libs.strip())
    reference_libs_flags = run(["pkg-config", "--libs", "opal-reference"], env=pc_env)
    if "-lopal_reference" not in reference_libs_flags or \
            "-lopal" not in reference_libs_flags.replace("-lopal_reference", "").split():
        raise Failure("pkg-config --libs opal-reference gives %s; expected -lopal_reference and -lopal"
                      % reference_libs_flags.strip())
    if args.c_compiler:
        pc_env["CC"] = args.c_compiler
    pc_build = os.path.join(work, "pkgconfig-build")
    os.makedirs(pc_build)
    for program, expected in (("consumer", runtime_libs), ("reference_consumer", reference_libs)):
        pc_binary = os.path.join(pc_build, program)
        run(["sh", os.path.join(consumer_src, "build_with_pkgconfig.sh"), pc_binary, program], env=pc_env)
        run_consumer(pc_binary, libdir, expected)
    print("packaging_consumer: OK")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Failure as e:
        print("FAIL: %s" % e)
        sys.exit(1)
