#!/usr/bin/env python3
"""Generates Opal's C# P/Invoke layer and the C layout dumper from the public C headers.

Every header in include/opal/*.h (opal.h first, the rest sorted) is parsed with libclang
(clang.cindex, Debian package python3-clang). From the parse this script writes:

  bindings/csharp/Opal.Native.g.cs      enums, blittable structs, callback delegates, DllImports
                                         and the numeric OPAL_* macros, all with their C names
  bindings/csharp/tests/layout_dump.c   prints "struct field offset size" for every public struct
                                         and field, to be compared with the C# marshaller's view

Both files are committed. `--check` regenerates in memory and fails (exit 1, with a diff) when a
committed file differs: the ctest test csharp_binding_up_to_date runs it.

Type mapping (see README.md next to this file):
  fixed-width integers, float, double   -> the C# type of the same width
  size_t / uintptr_t / intptr_t         -> UIntPtr / UIntPtr / IntPtr
  char                                  -> byte (fixed byte[] for char arrays: UTF-8)
  Opal enums                            -> the generated C# enum (int when a value is negative)
  foreign enums (VkFormat, ...)         -> int / uint (their underlying type)
  Opal structs by value                 -> the generated struct
  primitive arrays                      -> fixed buffers (the struct is then `unsafe`)
  pointers, opaque handles, callbacks,  -> IntPtr in struct fields and callback signatures
  dispatchable Vulkan handles
  non-dispatchable Vulkan handles       -> ulong (64 bits on every platform)
Functions get a raw overload (struct pointers as T*, so NULL can be passed) and, when they take
pointers, a `ref`/`out` overload. Anything the mapping cannot express faithfully (unions,
bitfields, `long`, foreign structs by value, ...) stops the generator with an error.
"""

import argparse
import ctypes
import difflib
import glob
import os
import re
import sys

try:
    import clang.cindex as ci
except ImportError:  # pragma: no cover - environment problem, reported clearly
    sys.stderr.write("generate.py: cannot import clang.cindex; install python3-clang (Debian) and run "
                     "this script with the interpreter that has it (e.g. /usr/bin/python3)\n")
    sys.exit(2)

CK = ci.CursorKind
TK = ci.TypeKind

SCRIPT_DIR = os.path.dirname(os.path.abspath(__file__))
REPO_ROOT = os.path.normpath(os.path.join(SCRIPT_DIR, "..", ".."))
DEFAULT_CS = os.path.join(SCRIPT_DIR, "Opal.Native.g.cs")
DEFAULT_LAYOUT_C = os.path.join(SCRIPT_DIR, "tests", "layout_dump.c")

CS_NAMESPACE = "Opal.Native"
CS_CLASS = "OpalNative"

CS_KEYWORDS = {
    "abstract", "as", "base", "bool", "break", "byte", "case", "catch", "char", "checked", "class",
    "const", "continue", "decimal", "default", "delegate", "do", "double", "else", "enum", "event",
    "explicit", "extern", "false", "finally", "fixed", "float", "for", "foreach", "goto", "if",
    "implicit", "in", "int", "interface", "internal", "is", "lock", "long", "namespace", "new", "null",
    "object", "operator", "out", "override", "params", "private", "protected", "public", "readonly",
    "ref", "return", "sbyte", "sealed", "short", "sizeof", "stackalloc", "static", "string", "struct",
    "switch", "this", "throw", "true", "try", "typeof", "uint", "ulong", "unchecked", "unsafe",
    "ushort", "using", "virtual", "void", "volatile", "while",
}

# Typedef names whose meaning is lost in the canonical type.
NAMED_TYPES = {
    "size_t": "UIntPtr",
    "uintptr_t": "UIntPtr",
    "intptr_t": "IntPtr",
    "ptrdiff_t": "IntPtr",
}

PRIMITIVE_KINDS = {
    TK.CHAR_S: "byte",  # char is text (UTF-8) in Opal's ABI: bytes on the C# side
    TK.CHAR_U: "byte",
    TK.SCHAR: "sbyte",
    TK.UCHAR: "byte",
    TK.SHORT: "short",
    TK.USHORT: "ushort",
    TK.INT: "int",
    TK.UINT: "uint",
    TK.LONG: "long",
    TK.ULONG: "ulong",
    TK.LONGLONG: "long",
    TK.ULONGLONG: "ulong",
    TK.FLOAT: "float",
    TK.DOUBLE: "double",
}
FIXED_BUFFER_TYPES = {"bool", "byte", "short", "int", "long", "char", "sbyte", "ushort", "uint",
                      "ulong", "float", "double"}


class GenerationError(Exception):
    pass


# ---- libclang entry points that clang.cindex 14 does not wrap --------------------------------------

class _EvalLib:
    """clang_Cursor_Evaluate and clang_Cursor_isMacroFunctionLike through ctypes."""

    KIND_INT = 1
    KIND_FLOAT = 2

    def __init__(self):
        lib = ci.conf.lib
        self.evaluate = lib.clang_Cursor_Evaluate
        self.evaluate.argtypes = [ci.Cursor]
        self.evaluate.restype = ctypes.c_void_p
        self.kind = lib.clang_EvalResult_getKind
        self.kind.argtypes = [ctypes.c_void_p]
        self.kind.restype = ctypes.c_int
        self.is_unsigned = lib.clang_EvalResult_isUnsignedInt
        self.is_unsigned.argtypes = [ctypes.c_void_p]
        self.is_unsigned.restype = ctypes.c_uint
        self.as_unsigned = lib.clang_EvalResult_getAsUnsigned
        self.as_unsigned.argtypes = [ctypes.c_void_p]
        self.as_unsigned.restype = ctypes.c_ulonglong
        self.as_longlong = lib.clang_EvalResult_getAsLongLong
        self.as_longlong.argtypes = [ctypes.c_void_p]
        self.as_longlong.restype = ctypes.c_longlong
        self.as_double = lib.clang_EvalResult_getAsDouble
        self.as_double.argtypes = [ctypes.c_void_p]
        self.as_double.restype = ctypes.c_double
        self.dispose = lib.clang_EvalResult_dispose
        self.dispose.argtypes = [ctypes.c_void_p]
        self.dispose.restype = None
        self.function_like = lib.clang_Cursor_isMacroFunctionLike
        self.function_like.argtypes = [ci.Cursor]
        self.function_like.restype = ctypes.c_uint

    def value(self, cursor):
        """Returns an int or float for a constant-initialised declaration, or None."""
        result = self.evaluate(cursor)
        if not result:
            return None
        try:
            kind = self.kind(result)
            if kind == self.KIND_INT:
                if self.is_unsigned(result):
                    return int(self.as_unsigned(result))
                return int(self.as_longlong(result))
            if kind == self.KIND_FLOAT:
                return float(self.as_double(result))
            return None
        finally:
            self.dispose(result)


# ---- model --------------------------------------------------------------------------------------

class Enum:
    def __init__(self, name, underlying, values, comment):
        self.name, self.underlying, self.values, self.comment = name, underlying, values, comment


class Field:
    def __init__(self, cs_decl, cs_name, c_designator, comment):
        self.cs_decl = cs_decl            # full C# declaration, without "public"
        self.cs_name = cs_name            # reflection name of the C# field
        self.c_designator = c_designator  # member designator for offsetof()
        self.comment = comment


class Struct:
    def __init__(self, name, fields, unsafe, structure_type, comment):
        self.name, self.fields, self.unsafe = name, fields, unsafe
        self.structure_type, self.comment = structure_type, comment


class Delegate:
    def __init__(self, name, ret, params, comment):
        self.name, self.ret, self.params, self.comment = name, ret, params, comment


class Function:
    def __init__(self, name, ret, raw_params, ref_params, comment):
        self.name, self.ret, self.raw_params, self.ref_params = name, ret, raw_params, ref_params
        self.comment = comment


class Constant:
    def __init__(self, name, cs_type, value, comment):
        self.name, self.cs_type, self.value, self.comment = name, cs_type, value, comment


# ---- parsing ------------------------------------------------------------------------------------

def public_headers(include_dir):
    headers = sorted(glob.glob(os.path.join(include_dir, "opal", "*.h")))
    if not headers:
        raise GenerationError("no headers found in %s" % os.path.join(include_dir, "opal"))
    core = os.path.join(include_dir, "opal", "opal.h")
    headers.sort(key=lambda h: (h != core, os.path.basename(h)))
    return headers


def clang_args(include_dir, extra_includes, language_std):
    args = ["-x", "c", "-std=" + language_std, "-I" + include_dir]
    for inc in extra_includes:
        args.append("-I" + inc)
    return args


def parse(index, source_name, source, args):
    tu = index.parse(source_name, args=args, unsaved_files=[(source_name, source)],
                     options=ci.TranslationUnit.PARSE_DETAILED_PROCESSING_RECORD)
    return tu


def fatal_diagnostics(tu, where):
    errors = [d for d in tu.diagnostics if d.severity >= ci.Diagnostic.Error]
    if errors:
        raise GenerationError("%s does not parse:\n  %s" % (where, "\n  ".join(str(d) for d in errors)))


def clean_comment(raw):
    """Turns a /** ... */ or /**< ... */ comment into plain text lines."""
    if not raw:
        return []
    text = raw.strip()
    for opener in ("/**<", "/**", "/*!<", "/*!", "/*", "///<", "///", "//"):
        if text.startswith(opener):
            text = text[len(opener):]
            break
    if text.endswith("*/"):
        text = text[:-2]
    lines = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("*"):
            line = line[1:].strip()
        if line.startswith("///") or line.startswith("//"):
            line = line.lstrip("/").strip()
        lines.append(line)
    while lines and not lines[0]:
        lines.pop(0)
    while lines and not lines[-1]:
        lines.pop()
    return lines


def xml_escape(text):
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def version_script_functions(version_script):
    with open(version_script, encoding="utf-8") as f:
        text = re.sub(r"/\*.*?\*/", " ", f.read(), flags=re.S)
    match = re.search(r"global:(.*?)local:", text, flags=re.S)
    if not match:
        raise GenerationError("%s has no global: ... local: section" % version_script)
    return set(re.findall(r"([A-Za-z_][A-Za-z0-9_]*)\s*;", match.group(1)))


class Generator:
    def __init__(self, include_dir, extra_includes):
        self.include_dir = os.path.realpath(include_dir)
        self.opal_dir = os.path.join(self.include_dir, "opal")
        self.extra_includes = extra_includes
        self.headers = public_headers(self.include_dir)
        self.index = ci.Index.create()
        self.eval = _EvalLib()
        self.enums = []
        self.structs = []
        self.delegates = []
        self.functions = []
        self.constants = []
        self.opal_enum_names = {}      # C enum type name -> C# enum name
        self.opal_struct_names = set()
        self.vk_dispatchable = set()
        self.vk_non_dispatchable = set()
        self.anon_names = {}           # USR of an anonymous struct/enum -> its typedef name
        # The functions libopal_bake and libopal_reference export (their version scripts'
        # global names), each with the name of its library constant; the rest are libopal's.
        cmake_dir = os.path.join(os.path.dirname(self.include_dir), "cmake")
        self.function_libraries = {}
        for script, constant in (("opal_bake.map", "BakeLibraryName"), ("opal_reference.map", "ReferenceLibraryName")):
            for name in version_script_functions(os.path.join(cmake_dir, script)):
                self.function_libraries[name] = constant

    # -- helpers --

    def is_public(self, cursor):
        loc = cursor.location
        if loc.file is None:
            return False
        return os.path.dirname(os.path.realpath(loc.file.name)) == self.opal_dir

    def header_rel(self, path):
        return os.path.relpath(path, self.include_dir).replace(os.sep, "/")

    def where(self, cursor):
        loc = cursor.location
        name = self.header_rel(loc.file.name) if loc.file else "?"
        return "%s:%d" % (name, loc.line)

    def decl_name(self, cursor):
        if cursor.is_anonymous():
            name = self.anon_names.get(cursor.get_usr())
            if name is None:
                return None
            return name
        return cursor.spelling

    # -- type mapping --

    def typedef_chain(self, t):
        """Yields the typedef names t passes through before reaching its canonical type."""
        while True:
            if t.kind == TK.ELABORATED:
                t = t.get_named_type()
                continue
            if t.kind == TK.TYPEDEF:
                yield t.get_typedef_name() or t.get_declaration().spelling
                t = t.get_declaration().underlying_typedef_type
                continue
            return

    def map_value_type(self, t, where):
        """C# type for a non-array value of type t in a struct field or signature."""
        for name in self.typedef_chain(t):
            if name in self.vk_non_dispatchable:
                return "ulong"
            if name in self.vk_dispatchable:
                return "IntPtr"
            if name in NAMED_TYPES:
                return NAMED_TYPES[name]
        canon = t.get_canonical()
        if canon.kind == TK.POINTER:
            return "IntPtr"
        if canon.kind == TK.ENUM:
            decl = canon.get_declaration()
            if self.is_public(decl):
                name = self.decl_name(decl)
                if name in self.opal_enum_names:
                    return self.opal_enum_names[name]
            # Foreign enums (VkFormat, VkImageLayout, ...): Vulkan defines every enum as a signed
            # 32-bit value (VkResult is negative), whatever underlying type the compiler picks.
            self.enum_underlying(decl, where)  # rejects non-32-bit enums
            return "int"
        if canon.kind == TK.RECORD:
            decl = canon.get_declaration()
            name = self.decl_name(decl)
            if decl.kind == CK.UNION_DECL:
                raise GenerationError("%s: unions are not allowed in the ABI (%s)" % (where, t.spelling))
            if self.is_public(decl) and name in self.opal_struct_names:
                return name
            raise GenerationError("%s: struct %s is not an Opal struct and cannot be passed by value"
                                  % (where, t.spelling))
        if canon.kind in (TK.LONG, TK.ULONG):
            chain = list(self.typedef_chain(t))
            if not chain:
                raise GenerationError("%s: plain `long` differs between platforms; use a fixed-width "
                                      "integer (%s)" % (where, t.spelling))
        if canon.kind == TK.BOOL:
            raise GenerationError("%s: _Bool is not allowed in the ABI; use uint32_t (%s)" % (where, t.spelling))
        if canon.kind in PRIMITIVE_KINDS:
            return PRIMITIVE_KINDS[canon.kind]
        raise GenerationError("%s: cannot map type %s (%s)" % (where, t.spelling, canon.kind))

    def enum_underlying(self, decl, where):
        kind = decl.enum_type.get_canonical().kind
        mapped = {TK.INT: "int", TK.UINT: "uint"}.get(kind)
        if mapped is None:
            raise GenerationError("%s: enum %s has a non-32-bit underlying type" % (where, decl.spelling))
        return mapped

    def map_return(self, t, where):
        if t.get_canonical().kind == TK.VOID:
            return "void"
        return self.map_value_type(t, where)

    def map_raw_param(self, t, where):
        """Raw overload: pointers to structs/primitives/handles become typed pointers."""
        canon = t.get_canonical()
        if canon.kind != TK.POINTER:
            return self.map_value_type(t, where)
        pointee = self.pointee(t)
        pcanon = pointee.get_canonical()
        if pcanon.kind in (TK.VOID, TK.FUNCTIONPROTO, TK.FUNCTIONNOPROTO, TK.CHAR_S, TK.CHAR_U):
            return "IntPtr"
        if pcanon.kind == TK.POINTER:
            return "IntPtr*"
        if pcanon.kind == TK.RECORD and self.decl_name(pcanon.get_declaration()) not in self.opal_struct_names:
            return "IntPtr"  # foreign struct (e.g. VkAllocationCallbacks): opaque here
        return self.map_value_type(pointee, where) + "*"

    def map_ref_param(self, t, where):
        """`ref` overload: typed pointers become ref/out; returns (prefix, type) or None."""
        raw = self.map_raw_param(t, where)
        if not raw.endswith("*"):
            return None
        pointee = self.pointee(t)
        if raw == "IntPtr*" and not pointee.is_const_qualified():
            return ("out", "IntPtr")
        return ("ref", raw[:-1])

    @staticmethod
    def pointee(t):
        while t.kind in (TK.ELABORATED, TK.TYPEDEF):
            t = t.get_named_type() if t.kind == TK.ELABORATED else t.get_declaration().underlying_typedef_type
        return t.get_pointee()

    def function_proto(self, t):
        """The function type behind a function-pointer type, keeping typedef sugar (size_t) when
        libclang exposes it, or None if t is not a function pointer."""
        canon = t.get_canonical()
        if canon.kind != TK.POINTER or canon.get_pointee().kind not in (TK.FUNCTIONPROTO, TK.FUNCTIONNOPROTO):
            return None
        sugared = self.pointee(t)
        if sugared.kind in (TK.FUNCTIONPROTO, TK.FUNCTIONNOPROTO):
            return sugared
        return canon.get_pointee()

    # -- passes --

    def collect(self):
        source = "".join('#include "%s"\n' % self.header_rel(h) for h in self.headers)
        args = clang_args(self.include_dir, self.extra_includes, "c99")
        tu = parse(self.index, "opal_bindgen.c", source, args)
        fatal_diagnostics(tu, "the public headers")
        top = list(tu.cursor.get_children())

        for c in top:
            if c.kind == CK.MACRO_INSTANTIATION and c.spelling in ("VK_DEFINE_HANDLE",
                                                                   "VK_DEFINE_NON_DISPATCHABLE_HANDLE"):
                tokens = [tok.spelling for tok in c.get_tokens()]
                if len(tokens) >= 4 and tokens[1] == "(":
                    target = self.vk_dispatchable if c.spelling == "VK_DEFINE_HANDLE" else self.vk_non_dispatchable
                    target.add(tokens[2])

        public = [c for c in top if self.is_public(c)]
        for c in public:
            if c.kind == CK.TYPEDEF_DECL:
                decl = c.underlying_typedef_type.get_canonical().get_declaration()
                if decl.kind in (CK.STRUCT_DECL, CK.ENUM_DECL, CK.UNION_DECL) and decl.is_anonymous():
                    self.anon_names.setdefault(decl.get_usr(), c.spelling)
        for c in public:
            if c.kind == CK.ENUM_DECL and c.is_definition():
                name = self.decl_name(c)
                if name:
                    self.opal_enum_names[name] = name
            elif c.kind == CK.STRUCT_DECL and c.is_definition():
                name = self.decl_name(c)
                if name is None:
                    raise GenerationError("%s: anonymous struct without a typedef name" % self.where(c))
                self.opal_struct_names.add(name)
            elif c.kind == CK.UNION_DECL:
                raise GenerationError("%s: unions are not allowed in the ABI" % self.where(c))

        seen = set()
        macros = []
        for c in public:
            key = (c.kind, c.spelling)
            if c.kind == CK.ENUM_DECL and c.is_definition():
                if key not in seen:
                    seen.add(key)
                    self.add_enum(c)
            elif c.kind == CK.STRUCT_DECL and c.is_definition():
                if key not in seen:
                    seen.add(key)
                    self.add_struct(c)
            elif c.kind == CK.TYPEDEF_DECL and self.function_proto(c.underlying_typedef_type):
                if key not in seen:
                    seen.add(key)
                    self.add_delegate(c)
            elif c.kind == CK.FUNCTION_DECL:
                if key not in seen:
                    seen.add(key)
                    self.add_function(c)
            elif c.kind == CK.MACRO_DEFINITION and c.spelling.startswith("OPAL_"):
                if not self.eval.function_like(c) and len(list(c.get_tokens())) > 1:
                    macros.append(c)
        self.add_constants(source, args, macros)

        if not self.functions:
            raise GenerationError("no functions found in the public headers")

    def add_enum(self, c):
        name = self.decl_name(c)
        values = []
        previous_raw = None
        for e in c.get_children():
            if e.kind != CK.ENUM_CONSTANT_DECL:
                continue
            raw = e.raw_comment
            # libclang 14 hands an undocumented enumerator the doc comment of the enumerator before
            # it; a leading comment cannot document two enumerators, so drop the repeat.
            if raw is not None and raw == previous_raw and not raw.lstrip().startswith(("/**<", "///<")):
                raw = None
            else:
                previous_raw = raw
            values.append((e.spelling, e.enum_value, clean_comment(raw)))
        if name is None:
            # An anonymous enum without a typedef: its enumerators become plain constants.
            underlying = self.enum_underlying(c, self.where(c))
            for e in c.get_children():
                if e.kind == CK.ENUM_CONSTANT_DECL:
                    self.constants.append(Constant(e.spelling, underlying, e.enum_value,
                                                   clean_comment(e.raw_comment)))
            return
        underlying = self.enum_underlying(c, self.where(c))
        self.enums.append(Enum(name, underlying, values, clean_comment(c.raw_comment)))

    def add_struct(self, c):
        name = self.decl_name(c)
        fields = []
        unsafe = False
        for f in c.type.get_fields():
            where = "%s (%s.%s)" % (self.where(f), name, f.spelling)
            if f.is_bitfield():
                raise GenerationError("%s: bitfields are not allowed in the ABI" % where)
            if not f.spelling or f.is_anonymous():
                raise GenerationError("%s: anonymous members are not allowed in the ABI" % where)
            comment = clean_comment(f.raw_comment)
            cs_name = escape(f.spelling)
            t = f.type
            canon = t.get_canonical()
            if canon.kind == TK.CONSTANTARRAY:
                count = 1
                elem = canon
                while elem.kind == TK.CONSTANTARRAY:
                    count *= elem.get_array_size()
                    elem = elem.get_array_element_type()
                elem_cs = self.map_value_type(elem, where)
                if elem_cs in FIXED_BUFFER_TYPES:
                    unsafe = True
                    fields.append(Field("fixed %s %s[%d]" % (elem_cs, cs_name, count), f.spelling,
                                        f.spelling, comment))
                elif canon.get_array_element_type().kind == TK.CONSTANTARRAY:
                    raise GenerationError("%s: multi-dimensional arrays of %s are not supported"
                                          % (where, elem_cs))
                else:
                    for i in range(count):
                        fields.append(Field("%s %s_%d" % (elem_cs, f.spelling, i), "%s_%d" % (f.spelling, i),
                                            "%s[%d]" % (f.spelling, i), comment if i == 0 else []))
            elif canon.kind in (TK.INCOMPLETEARRAY, TK.VARIABLEARRAY, TK.DEPENDENTSIZEDARRAY):
                raise GenerationError("%s: flexible array members are not allowed in the ABI" % where)
            else:
                fields.append(Field("%s %s" % (self.map_value_type(t, where), cs_name), f.spelling,
                                    f.spelling, comment))
        if not fields:
            raise GenerationError("%s: struct %s has no fields" % (self.where(c), name))
        structure_type = None
        first = next(iter(c.type.get_fields()))
        header_struct = "opal_struct_header"
        if first.spelling == "header" and first.type.get_canonical().get_declaration().spelling == header_struct:
            # Resolved against opal_structure_type in render_cs (the enum may come later).
            structure_type = "OPAL_STRUCTURE_TYPE_" + (name[len("opal_"):] if name.startswith("opal_")
                                                       else name).upper()
        self.structs.append(Struct(name, fields, unsafe, structure_type, clean_comment(c.raw_comment)))

    def enums_by_name(self, enum_name):
        for e in self.enums:
            if e.name == enum_name:
                return [v[0] for v in e.values]
        return []

    def add_delegate(self, c):
        proto = self.function_proto(c.underlying_typedef_type)
        where = self.where(c)
        if proto.kind == TK.FUNCTIONPROTO and proto.is_function_variadic():
            raise GenerationError("%s: variadic callbacks are not allowed in the ABI" % where)
        ret = self.map_return(proto.get_result(), where)
        # Parameter names come from the typedef's PARM_DECL children.
        names = [p.spelling for p in c.get_children() if p.kind == CK.PARM_DECL]
        params = []
        for i, pt in enumerate(proto.argument_types()):
            pname = names[i] if i < len(names) and names[i] else "arg%d" % i
            params.append("%s %s" % (self.map_value_type(pt, where), escape(pname)))
        self.delegates.append(Delegate(c.spelling, ret, params, clean_comment(c.raw_comment)))

    def add_function(self, c):
        where = self.where(c)
        if c.type.kind == TK.FUNCTIONPROTO and c.type.is_function_variadic():
            raise GenerationError("%s: variadic functions are not allowed in the ABI" % where)
        if c.type.kind == TK.FUNCTIONNOPROTO:
            raise GenerationError("%s: %s needs a prototype: write (void)" % (where, c.spelling))
        ret = self.map_return(c.result_type, where)
        raw, ref, any_ref = [], [], False
        for i, p in enumerate(c.get_arguments()):
            pname = escape(p.spelling or "arg%d" % i)
            raw.append("%s %s" % (self.map_raw_param(p.type, where), pname))
            r = self.map_ref_param(p.type, where)
            if r is None:
                ref.append("%s %s" % (self.map_raw_param(p.type, where), pname))
            else:
                any_ref = True
                ref.append("%s %s %s" % (r[0], r[1], pname))
        self.functions.append(Function(c.spelling, ret, raw, ref if any_ref else None,
                                       clean_comment(c.raw_comment)))

    def add_constants(self, source, args, macros):
        if not macros:
            return
        probe = [source]
        for m in macros:
            probe.append("static const __typeof__((%s)) opal_bindgen_value_%s = (%s);\n" % (m.spelling, m.spelling,
                                                                                           m.spelling))
        gnu_args = [a if not a.startswith("-std=") else "-std=gnu99" for a in args]
        tu = parse(self.index, "opal_bindgen_macros.c", "".join(probe), gnu_args)
        bad_lines = set()
        for d in tu.diagnostics:
            if d.severity >= ci.Diagnostic.Error and d.location.file is not None \
                    and os.path.basename(d.location.file.name) == "opal_bindgen_macros.c":
                bad_lines.add(d.location.line)
        by_name = {m.spelling: m for m in macros}
        for c in tu.cursor.get_children():
            if c.kind != CK.VAR_DECL or not c.spelling.startswith("opal_bindgen_value_"):
                continue
            if c.location.line in bad_lines:
                continue  # not an expression (e.g. OPAL_API): not a constant
            macro_name = c.spelling[len("opal_bindgen_value_"):]
            kind = c.type.get_canonical().kind
            cs_type = {TK.INT: "int", TK.UINT: "uint", TK.LONG: "long", TK.ULONG: "ulong",
                       TK.LONGLONG: "long", TK.ULONGLONG: "ulong", TK.FLOAT: "float",
                       TK.DOUBLE: "double"}.get(kind)
            if cs_type is None:
                continue  # strings, pointers: not plain numbers
            value = self.eval.value(c)
            if value is None:
                continue
            m = by_name[macro_name]
            self.constants.append(Constant(macro_name, cs_type, value, clean_comment(m.raw_comment)))

    # -- output --

    def header_list(self):
        return ", ".join(self.header_rel(h) for h in self.headers)

    def render_cs(self):
        out = []
        w = out.append
        w("// <auto-generated>")
        w("// Generated by bindings/csharp/generate.py from %s." % self.header_list())
        w("// Do not edit: change the headers and regenerate (cmake --build <build> --target csharp_generate).")
        w("// The ctest test csharp_binding_up_to_date fails when this file is out of date.")
        w("// </auto-generated>")
        w("")
        w("using System;")
        w("using System.Runtime.InteropServices;")
        w("")
        w("namespace %s" % CS_NAMESPACE)
        w("{")
        for e in self.enums:
            emit_doc(w, e.comment, "    ")
            w("    public enum %s : %s" % (e.name, e.underlying))
            w("    {")
            for vname, value, comment in e.values:
                emit_doc(w, comment, "        ")
                w("        %s = %s," % (vname, format_int(value)))
            w("    }")
            w("")
        # Each public header declares its structure types in its own enum (opal.h, "identifier
        # ranges"): opal_structure_type, opal_prt_structure_type, ...
        structure_types = {value: e.name for e in self.enums if e.name.endswith("structure_type")
                           for value in (v[0] for v in e.values)}
        for s in self.structs:
            emit_doc(w, s.comment, "    ")
            w("    [StructLayout(LayoutKind.Sequential)]")
            w("    public %sstruct %s" % ("unsafe " if s.unsafe else "", s.name))
            w("    {")
            for f in s.fields:
                emit_doc(w, f.comment, "        ")
                w("        public %s;" % f.cs_decl)
            if s.structure_type in structure_types:
                w("")
                w("        /// <summary>The value header.type must hold for this struct.</summary>")
                w("        public const %s StructureType = %s.%s;"
                  % (structure_types[s.structure_type], structure_types[s.structure_type], s.structure_type))
                w("")
                w("        /// <summary>A zeroed struct (\"defaults\") with header.type and header.size set.</summary>")
                w("        public static %s Create()" % s.name)
                w("        {")
                w("            var value = default(%s);" % s.name)
                w("            value.header.type = (uint)StructureType;")
                w("            value.header.size = (uint)Marshal.SizeOf(typeof(%s));" % s.name)
                w("            return value;")
                w("        }")
            w("    }")
            w("")
        for d in self.delegates:
            emit_doc(w, d.comment, "    ")
            w("    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]")
            w("    public delegate %s %s(%s);" % (d.ret, d.name, ", ".join(d.params)))
            w("")
        w("    public static unsafe class %s" % CS_CLASS)
        w("    {")
        w("        /// <summary>The native library name given to DllImport (libopal.so, opal.dll, libopal.dylib).</summary>")
        w("        public const string LibraryName = \"opal\";")
        w("        /// <summary>The bakers' native library (libopal_bake.so, opal_bake.dll, libopal_bake.dylib).</summary>")
        w("        public const string BakeLibraryName = \"opal_bake\";")
        w("        /// <summary>The CPU reference renderers' native library (libopal_reference.so, opal_reference.dll,")
        w("        /// libopal_reference.dylib): test oracles, which a game need not ship.</summary>")
        w("        public const string ReferenceLibraryName = \"opal_reference\";")
        if self.constants:
            w("")
        for k in self.constants:
            emit_doc(w, k.comment, "        ")
            w("        public const %s %s = %s;" % (k.cs_type, k.name, format_const(k.cs_type, k.value)))
        for fn in self.functions:
            library = self.function_libraries.get(fn.name, "LibraryName")
            w("")
            emit_doc(w, fn.comment, "        ")
            w("        [DllImport(%s, EntryPoint = \"%s\", CallingConvention = CallingConvention.Cdecl, "
              "ExactSpelling = true)]" % (library, fn.name))
            w("        public static extern %s %s(%s);" % (fn.ret, fn.name, ", ".join(fn.raw_params)))
            if fn.ref_params is not None:
                w("")
                w("        [DllImport(%s, EntryPoint = \"%s\", CallingConvention = CallingConvention.Cdecl, "
                  "ExactSpelling = true)]" % (library, fn.name))
                w("        public static extern %s %s(%s);" % (fn.ret, fn.name, ", ".join(fn.ref_params)))
        w("    }")
        w("}")
        return "\n".join(out) + "\n"

    def render_layout_c(self):
        out = []
        w = out.append
        w("/* Generated by bindings/csharp/generate.py from %s. Do not edit." % self.header_list())
        w(" *")
        w(" * Prints one line per public struct (\"<struct> (struct) 0 <sizeof>\") and one per field")
        w(" * (\"<struct> <field> <offsetof> <sizeof>\"), named as the C# binding names them; the layout")
        w(" * test compares this with what the C# marshaller computes for Opal.Native. */")
        w("#include <stddef.h>")
        w("#include <stdio.h>")
        w("")
        for h in self.headers:
            w("#include \"%s\"" % self.header_rel(h))
        w("")
        w("#define OPAL_LAYOUT_STRUCT(T) \\")
        w("    printf(\"%s (struct) 0 %lu\\n\", #T, (unsigned long)sizeof(T))")
        w("#define OPAL_LAYOUT_FIELD(T, name, member) \\")
        w("    printf(\"%s %s %lu %lu\\n\", #T, name, (unsigned long)offsetof(T, member), \\")
        w("           (unsigned long)sizeof(((T*)0)->member))")
        w("")
        w("int main(void)")
        w("{")
        for s in self.structs:
            w("    OPAL_LAYOUT_STRUCT(%s);" % s.name)
            for f in s.fields:
                w("    OPAL_LAYOUT_FIELD(%s, \"%s\", %s);" % (s.name, f.cs_name, f.c_designator))
        w("    return 0;")
        w("}")
        return "\n".join(out) + "\n"


def escape(name):
    return "@" + name if name in CS_KEYWORDS else name


def emit_doc(w, lines, indent):
    if not lines:
        return
    if len(lines) == 1:
        w(indent + "/// <summary>" + xml_escape(lines[0]) + "</summary>")
        return
    w(indent + "/// <summary>")
    for line in lines:
        w((indent + "/// " + xml_escape(line)).rstrip())
    w(indent + "/// </summary>")


def format_int(value):
    if value >= 0x10000:
        return "0x%X" % value
    return str(value)


def format_const(cs_type, value):
    if cs_type == "float":
        return repr(float(value)) + "f"
    if cs_type == "double":
        return repr(float(value))
    suffix = {"uint": "u", "ulong": "ul", "long": "L"}.get(cs_type, "")
    return format_int(value) + suffix


def write_or_check(path, content, check):
    """Returns True when the file is (or now is) up to date."""
    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            current = f.read()
    except FileNotFoundError:
        current = None
    if current == content:
        return True
    if check:
        rel = os.path.relpath(path, REPO_ROOT)
        if current is None:
            sys.stderr.write("%s is missing\n" % rel)
        else:
            diff = difflib.unified_diff(current.splitlines(True), content.splitlines(True),
                                        fromfile=rel + " (committed)", tofile=rel + " (generated)")
            sys.stderr.writelines(diff)
        return False
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(content)
    os.replace(tmp, path)
    return True


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--include-dir", default=os.path.join(REPO_ROOT, "include"),
                    help="directory holding opal/*.h (default: the repository's include/)")
    ap.add_argument("-I", dest="extra_includes", action="append", default=[],
                    help="extra include directory for the parse (e.g. where vulkan/vulkan_core.h lives)")
    ap.add_argument("--cs-out", default=DEFAULT_CS, help="C# output (default: %(default)s)")
    ap.add_argument("--layout-c-out", default=DEFAULT_LAYOUT_C, help="C layout dumper output")
    ap.add_argument("--check", action="store_true",
                    help="do not write; exit 1 with a diff if an output file is not what would be generated")
    ap.add_argument("--libclang", help="path to libclang.so if clang.cindex does not find it")
    args = ap.parse_args(argv)

    if args.libclang:
        ci.Config.set_library_file(args.libclang)
    try:
        gen = Generator(args.include_dir, args.extra_includes)
        gen.collect()
        cs = gen.render_cs()
        layout = gen.render_layout_c()
    except GenerationError as e:
        sys.stderr.write("generate.py: error: %s\n" % e)
        return 2

    ok = write_or_check(args.cs_out, cs, args.check)
    ok = write_or_check(args.layout_c_out, layout, args.check) and ok
    if args.check:
        if not ok:
            sys.stderr.write("generate.py: the C# binding is out of date with the headers; regenerate with "
                             "`cmake --build <build> --target csharp_generate` and commit the result\n")
            return 1
        print("generate.py: %d enums, %d structs, %d callbacks, %d functions, %d constants: up to date"
              % (len(gen.enums), len(gen.structs), len(gen.delegates), len(gen.functions), len(gen.constants)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
