#!/usr/bin/env python3
"""Generates Pendant's vendor-neutral message code from idl/*.idl (stdlib only).

For every IDL file X.idl it writes, into OUT:
  include/pendant/msg/X.hpp   neutral structs (pendant::msg), enums, diff(), random_fill(), Traits<T>
  X_support.cpp               diff() and random_fill() definitions
  X_cyclone.hpp / .cpp        neutral <-> idlc C struct copies and TypeOps (Cyclone part)
  X_fastdds.hpp / .cpp        neutral <-> fastddsgen class copies and TypeOps (Fast DDS part)
and once: include/pendant/msg/all.hpp (every header, and AllTopics, a tuple of every topic type).

The IDL subset (anything else is an error naming file and line), one declaration per line:
  #include "other.idl"            module name {   };   (and #ifndef/#define/#endif guards)
  enum Name {  ENUMERATOR, ...  };
  @final struct Name { [@key] type name[N]?;  // comment ... };
  // @topic: some/topic/name      (just before a struct: makes it a topic type)
Types: boolean char octet int8 uint8 int16 int32 int64 uint16 uint32 uint64 float double, enums and
structs of this module, one-dimensional fixed arrays.

Modules (FLAVOURS): pendant::wire (Pendant's own messages, C++ pendant::msg::X, on the wire
"pendant::wire::X") or px4_msgs::msg::dds_ (PX4's messages as the Micro XRCE-DDS Agent writes them,
idl/px4: IDL struct X_ is C++ pendant::msg::px4::X, on the wire "px4_msgs::msg::dds_::X_").
px4_msgs topic types are listed in Px4Topics (pendant/msg/px4_topics.hpp), not in all.hpp's
AllTopics (their topic names depend on the vehicle's namespace: runtime/dds px4_topic.hpp). No strings, sequences, unions, optionals: messages are
fixed-size so no sample allocates.
"""
import argparse
import os
import re
import sys

PRIMITIVES = {
    "boolean": "bool", "char": "char", "octet": "std::uint8_t",
    "int8": "std::int8_t", "uint8": "std::uint8_t",
    "int16": "std::int16_t", "int32": "std::int32_t", "int64": "std::int64_t",
    "uint16": "std::uint16_t", "uint32": "std::uint32_t", "uint64": "std::uint64_t",
    "float": "float", "double": "double",
}
INTS = {"octet", "int8", "uint8", "int16", "int32", "int64", "uint16", "uint32", "uint64"}


class IdlError(Exception):
    pass


class Flavour:
    """How one IDL module maps to C++ and to each vendor's generated names."""

    def __init__(self, modules, neutral_ns, strip_underscore):
        self.modules = modules
        self.scope = "::".join(modules)                  # IDL scope, Fast DDS C++ namespace
        self.c_prefix = "_".join(modules) + "_"          # idlc C names: scope joined with _
        self.neutral_ns = neutral_ns                     # namespace of the neutral structs
        self.strip = strip_underscore                    # px4_msgs: X_ -> X

    def cpp(self, idl_name):
        return idl_name[:-1] if self.strip and idl_name.endswith("_") else idl_name

    def qualified(self, idl_name):
        """The neutral type as named from inside namespace pendant::msg."""
        rel = self.neutral_ns[len("pendant::msg"):].lstrip(":")
        return (rel + "::" if rel else "") + self.cpp(idl_name)

    def ops_suffix(self, idl_name):
        rel = self.neutral_ns[len("pendant::msg"):].lstrip(":")
        return (rel + "_" if rel else "") + self.cpp(idl_name)


FLAVOURS = [Flavour(["pendant", "wire"], "pendant::msg", False),
            Flavour(["px4_msgs", "msg", "dds_"], "pendant::msg::px4", True)]


class Member:
    def __init__(self, type_, name, array, key, comment):
        self.type, self.name, self.array, self.key, self.comment = type_, name, array, key, comment


class Struct:
    def __init__(self, name, topic, comment):
        self.name, self.topic, self.comment, self.members = name, topic, comment, []


class Enum:
    def __init__(self, name, comment):
        self.name, self.comment, self.values = name, comment, []


class IdlFile:
    def __init__(self, path):
        self.path = path
        self.stem = os.path.splitext(os.path.basename(path))[0]
        self.includes = []
        self.modules = []
        self.decls = []  # Struct or Enum, in order
        self.head_comment = []


def parse(path, known):
    f = IdlFile(path)
    pending_comment, pending_topic, final = [], None, False
    cur = None
    module_depth = 0
    started = False

    def err(lineno, msg):
        raise IdlError(f"{path}:{lineno}: {msg}")

    with open(path, encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    for lineno, raw in enumerate(lines, 1):
        line = raw.strip()
        comment = ""
        if "//" in line:
            line, comment = line.split("//", 1)
            line, comment = line.strip(), comment.strip()
        if not line:
            if comment.startswith("@topic:"):
                pending_topic = comment[len("@topic:"):].strip()
            elif comment:
                if not started and module_depth == 0:
                    f.head_comment.append(comment)
                else:
                    pending_comment.append(comment)
            elif not started:
                started = bool(f.head_comment)
            continue
        started = True
        if line.startswith("#include"):
            m = re.fullmatch(r'#include\s+"([A-Za-z0-9_]+)\.idl"', line)
            if not m:
                err(lineno, f"unsupported include: {line}")
            f.includes.append(m.group(1))
            continue
        if re.fullmatch(r"#(ifndef|define|endif)\b.*", line):
            continue
        m = re.fullmatch(r"module\s+([A-Za-z_]\w*)\s*\{", line)
        if m:
            if cur:
                err(lineno, "module inside a declaration")
            if module_depth == len(f.modules):
                f.modules.append(m.group(1))
            module_depth += 1
            continue
        if line == "@final":
            final = True
            continue
        m = re.fullmatch(r"(@final\s+)?struct\s+([A-Za-z_]\w*)\s*\{", line)
        if m:
            if not (final or m.group(1)):
                err(lineno, f"struct {m.group(2)} must be @final (docs/dds-interop.md: appendable types "
                            "fail silently between vendors)")
            cur = Struct(m.group(2), pending_topic, pending_comment)
            pending_comment, pending_topic, final = [], None, False
            continue
        m = re.fullmatch(r"enum\s+([A-Za-z_]\w*)\s*\{", line)
        if m:
            cur = Enum(m.group(1), pending_comment)
            pending_comment = []
            continue
        if line == "};":
            if cur:
                if isinstance(cur, Struct) and not cur.members:
                    err(lineno, f"empty struct {cur.name}")
                f.decls.append(cur)
                known[cur.name] = cur
                cur = None
            else:
                module_depth -= 1
            continue
        if isinstance(cur, Enum):
            m = re.fullmatch(r"([A-Za-z_]\w*)\s*,?", line)
            if not m:
                err(lineno, f"bad enumerator: {line}")
            cur.values.append((m.group(1), comment))
            continue
        if isinstance(cur, Struct):
            m = re.fullmatch(r"(@key\s+)?([A-Za-z_]\w*)\s+([A-Za-z_]\w*)\s*(\[\s*(\d+)\s*\])?\s*;", line)
            if not m:
                err(lineno, f"unsupported member (fixed-size types only): {line}")
            type_ = m.group(2)
            if type_ not in PRIMITIVES and type_ not in known:
                err(lineno, f"unknown type {type_} (declare it before use; strings and sequences are "
                            "not allowed)")
            array = int(m.group(5)) if m.group(5) else None
            cur.members.append(Member(type_, m.group(3), array, bool(m.group(1)), comment))
            continue
        err(lineno, f"unsupported IDL: {line}")
    if cur:
        err(len(lines), "unterminated declaration")
    for fl in FLAVOURS:
        if f.modules == fl.modules:
            f.flavour = fl
            return f
    err(1, "declarations must be in module " + " or ".join(fl.scope for fl in FLAVOURS))


def wire_enums(idl_dir=None):
    """{EnumName: {ENUMERATOR: wire value}} of every IDL file in idl_dir (default: this file's
    idl/), for Python tools that read the stack's CSV traces, which hold enums as their wire
    values (an IDL enum is a uint32 numbered from 0 in declaration order)."""
    idl_dir = idl_dir or os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    known, out, done = {}, {}, set()

    def load(stem):  # includes first: a type is declared before its use
        if stem in done:
            return
        done.add(stem)
        path = os.path.join(idl_dir, stem + ".idl")
        with open(path, encoding="utf-8") as fh:
            for inc in re.findall(r'^\s*#include\s+"(\w+)\.idl"', fh.read(), re.M):
                load(inc)
        parse(path, known)

    for name in sorted(os.listdir(idl_dir)):
        if name.endswith(".idl"):
            load(name[:-4])
    for d in known.values():
        if isinstance(d, Enum):
            out[d.name] = {v: i for i, (v, _) in enumerate(d.values)}
    return out


def neutral_type(t, known):
    if t in PRIMITIVES:
        return PRIMITIVES[t]
    return known[t].flavour.cpp(t) if hasattr(known[t], "flavour") else t


def cpp_member_type(m, known):
    t = neutral_type(m.type, known)
    return f"std::array<{t}, {m.array}>" if m.array else t


def gen_header(f, known):
    o = []
    o.append("// Generated by idl/gen/pendant_idlgen.py from idl/%s.idl. Do not edit." % f.stem)
    for c in f.head_comment:
        o.append("// " + c)
    o.append("#pragma once\n")
    o.append("#include <array>\n#include <cstdint>\n#include <random>\n#include <string>\n"
             "#include <string_view>\n#include <vector>\n")
    o.append('#include "pendant/msg/type_ops.hpp"')
    for inc in f.includes:
        o.append(f'#include "pendant/msg/{inc}.hpp"')
    fl = f.flavour
    o.append(f"\nnamespace {fl.neutral_ns} {{\n")
    traits = []  # outside pendant::msg they go after the types, into pendant::msg
    for d in f.decls:
        name = fl.cpp(d.name)
        for c in d.comment:
            o.append("// " + c)
        if isinstance(d, Enum):
            o.append(f"enum class {d.name} : std::uint32_t {{")
            for i, (v, c) in enumerate(d.values):
                o.append(f"  {v} = {i},{'  // ' + c if c else ''}")
            o.append("};")
            o.append(f"inline constexpr std::uint32_t k{d.name}Count = {len(d.values)};\n")
            continue
        o.append(f"struct {name} {{")
        for m in d.members:
            c = ("  // " + ("key. " if m.key else "") + m.comment) if (m.comment or m.key) else ""
            o.append(f"  {cpp_member_type(m, known)} {m.name}{{}};{c}")
        o.append(f"\n  bool operator==(const {name}&) const = default;")
        o.append("};\n")
        o.append(f"/// Appends to `out` the path of every field where a and b differ (prefix + name).")
        o.append(f"void diff(const {name}& a, const {name}& b, const std::string& prefix,"
                 " std::vector<std::string>& out);")
        o.append(f"/// Fills every field with random values (finite numbers, valid enumerators, "
                 "NUL-terminated printable text).")
        o.append(f"void random_fill({name}& sample, std::mt19937_64& rng);\n")
        if d.topic:
            t = traits if fl.neutral_ns != "pendant::msg" else o
            t.append("template <>")
            t.append(f"struct Traits<{fl.qualified(d.name)}> {{")
            t.append(f'  static constexpr std::string_view kTopicName = "{d.topic}";')
            t.append(f'  static constexpr std::string_view kTypeName = "{fl.scope}::{d.name}";')
            t.append("  static const TypeOps& ops();")
            t.append("};\n")
    o.append(f"}}  // namespace {fl.neutral_ns}")
    if traits:
        o.append("\nnamespace pendant::msg {\n")
        o += traits
        o.append("}  // namespace pendant::msg")
    return "\n".join(o) + "\n"


def gen_support(f, known):
    fl = f.flavour
    o = [f"// Generated by idl/gen/pendant_idlgen.py from idl/{f.stem}.idl. Do not edit.",
         f'#include "pendant/msg/{f.stem}.hpp"\n', "#include <limits>\n", f"namespace {fl.neutral_ns} {{\n"]
    for d in f.decls:
        if isinstance(d, Enum):
            continue
        name = fl.cpp(d.name)
        o.append(f"void diff(const {name}& a, const {name}& b, const std::string& prefix,"
                 " std::vector<std::string>& out) {")
        for m in d.members:
            if m.array:
                o.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) {{")
                acc, path = f"{m.name}[i]", f'prefix + "{m.name}[" + std::to_string(i) + "]"'
                ind = "    "
            else:
                acc, path, ind = m.name, f'prefix + "{m.name}"', "  "
            if m.type in known and isinstance(known[m.type], Struct):
                o.append(f"{ind}diff(a.{acc}, b.{acc}, {path} + \".\", out);")
            else:
                o.append(f"{ind}if (!(a.{acc} == b.{acc})) out.push_back({path});")
            if m.array:
                o.append("  }")
        o.append("}\n")
        o.append(f"void random_fill({name}& sample, std::mt19937_64& rng) {{")
        o.append("  [[maybe_unused]] std::uniform_real_distribution<double> real(-1000.0, 1000.0);")
        for m in d.members:
            if m.array:
                o.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) {{")
                acc, ind = f"sample.{m.name}[i]", "    "
            else:
                acc, ind = f"sample.{m.name}", "  "
            t = m.type
            if t in known and isinstance(known[t], Struct):
                o.append(f"{ind}random_fill({acc}, rng);")
            elif t in known:
                o.append(f"{ind}{acc} = static_cast<{t}>(rng() % k{t}Count);")
            elif t == "boolean":
                o.append(f"{ind}{acc} = (rng() & 1U) != 0U;")
            elif t == "char":
                if m.array:
                    o.append(f"{ind}{acc} = (i + 1 == {m.array}) ? '\\0' : "
                             "static_cast<char>(' ' + static_cast<int>(rng() % 95U));")
                else:
                    o.append(f"{ind}{acc} = static_cast<char>(' ' + static_cast<int>(rng() % 95U));")
            elif t in ("float", "double"):
                o.append(f"{ind}{acc} = static_cast<{PRIMITIVES[t]}>(real(rng));")
            else:
                o.append(f"{ind}{acc} = static_cast<{PRIMITIVES[t]}>(rng());")
            if m.array:
                o.append("  }")
        o.append("}\n")
    o.append(f"}}  // namespace {fl.neutral_ns}")
    return "\n".join(o) + "\n"


def gen_vendor(f, known, vendor):
    """Conversions neutral <-> vendor type. Cyclone: C struct pendant_wire_X with plain members.
    Fast DDS: class pendant::wire::X with reference accessors x() and std::array for arrays."""
    cy = vendor == "cyclone"
    fl = f.flavour
    vt = (lambda n: f"{fl.c_prefix}{n}") if cy else (lambda n: f"{fl.scope}::{n}")
    nt = fl.qualified  # neutral type as named from pendant::msg
    acc = (lambda m: m.name) if cy else (lambda m: m.name + "()")
    ns = f"pendant::msg::{vendor}_conv"
    h = [f"// Generated by idl/gen/pendant_idlgen.py from idl/{f.stem}.idl. Do not edit.",
         "#pragma once\n", f'#include "pendant/msg/{f.stem}.hpp"']
    h.append(f'#include "{f.stem}.h"' if cy else f'#include "{f.stem}PubSubTypes.h"')
    for inc in f.includes:
        h.append(f'#include "{inc}_{vendor}.hpp"')
    h.append(f"\nnamespace {ns} {{\n")
    c = [f"// Generated by idl/gen/pendant_idlgen.py from idl/{f.stem}.idl. Do not edit.",
         f'#include "{f.stem}_{vendor}.hpp"\n', f"namespace {ns} {{\n"]
    for d in f.decls:
        if isinstance(d, Enum):
            continue
        h.append(f"void to_vendor(const {nt(d.name)}& in, {vt(d.name)}& out) noexcept;")
        h.append(f"void from_vendor(const {vt(d.name)}& in, {nt(d.name)}& out) noexcept;")
        for direction in ("to", "from"):
            if direction == "to":
                c.append(f"void to_vendor(const {nt(d.name)}& in, {vt(d.name)}& out) noexcept {{")
            else:
                c.append(f"void from_vendor(const {vt(d.name)}& in, {nt(d.name)}& out) noexcept {{")
            for m in d.members:
                src_n = m.name if direction == "to" else acc(m)
                dst_n = acc(m) if direction == "to" else m.name
                idx = "[i]" if m.array else ""
                ind = "  "
                if m.array:
                    c.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) {{")
                    ind = "    "
                s, t = f"in.{src_n}{idx}", f"out.{dst_n}{idx}"
                if m.type in known and isinstance(known[m.type], Struct):
                    c.append(f"{ind}{direction}_vendor({s}, {t});")
                elif m.type in known:  # enum
                    target = vt(m.type) if direction == "to" else nt(m.type)
                    c.append(f"{ind}{t} = static_cast<{target}>(static_cast<std::uint32_t>({s}));")
                else:
                    c.append(f"{ind}{t} = {s};")
                if m.array:
                    c.append("  }")
            c.append("}\n")
    h.append(f"\n}}  // namespace {ns}")
    c.append(f"}}  // namespace {ns}\n")
    # TypeOps: one per topic type, split across the two vendor files (each defines its part).
    c.append("namespace pendant::msg {\n")
    for d in f.decls:
        if isinstance(d, Struct) and d.topic:
            fn = f"{vendor}_ops_{fl.ops_suffix(d.name)}"
            dn = nt(d.name)
            c.append(f"// Used by Traits<{dn}>::ops() (generated in {f.stem}_ops.cpp).")
            c.append(f"void {fn}(TypeOps& ops) {{")
            if cy:
                c.append(f"  ops.cyclone_descriptor = &{vt(d.name)}_desc;")
                c.append(f"  ops.to_cyclone = [](const void* n, void* v) noexcept {{ {ns}::to_vendor("
                         f"*static_cast<const {dn}*>(n), *static_cast<{vt(d.name)}*>(v)); }};")
                c.append(f"  ops.from_cyclone = [](const void* v, void* n) noexcept {{ {ns}::from_vendor("
                         f"*static_cast<const {vt(d.name)}*>(v), *static_cast<{dn}*>(n)); }};")
            else:
                c.append(f"  ops.new_fastdds_type = []() -> void* {{ return new {fl.scope}::{d.name}PubSubType(); }};")
                c.append(f"  ops.to_fastdds = [](const void* n, void* v) noexcept {{ {ns}::to_vendor("
                         f"*static_cast<const {dn}*>(n), *static_cast<{vt(d.name)}*>(v)); }};")
                c.append(f"  ops.from_fastdds = [](const void* v, void* n) noexcept {{ {ns}::from_vendor("
                         f"*static_cast<const {vt(d.name)}*>(v), *static_cast<{dn}*>(n)); }};")
            c.append("}\n")
    c.append("}  // namespace pendant::msg")
    return "\n".join(h) + "\n", "\n".join(c) + "\n"


def gen_ops(f):
    o = [f"// Generated by idl/gen/pendant_idlgen.py from idl/{f.stem}.idl. Do not edit.",
         f'#include "pendant/msg/{f.stem}.hpp"\n', "namespace pendant::msg {\n"]
    fl = f.flavour
    for d in f.decls:
        if isinstance(d, Struct) and d.topic:
            sfx, dn = fl.ops_suffix(d.name), fl.qualified(d.name)
            o.append(f"void cyclone_ops_{sfx}(TypeOps& ops);")
            o.append(f"void fastdds_ops_{sfx}(TypeOps& ops);")
            o.append(f"const TypeOps& Traits<{dn}>::ops() {{")
            o.append("  static const TypeOps kOps = [] {")
            o.append(f"    TypeOps ops{{}};")
            o.append(f"    ops.type_name = Traits<{dn}>::kTypeName;")
            o.append(f"    ops.neutral_size = sizeof({dn});")
            o.append(f"    cyclone_ops_{sfx}(ops);")
            o.append(f"    fastdds_ops_{sfx}(ops);")
            o.append("    return ops;")
            o.append("  }();")
            o.append("  return kOps;")
            o.append("}\n")
    o.append("}  // namespace pendant::msg")
    return "\n".join(o) + "\n"


def write_if_changed(path, text):
    """Keeps timestamps of unchanged outputs so a rebuild with nothing changed does no work."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    try:
        with open(path, encoding="utf-8") as fh:
            if fh.read() == text:
                return
    except FileNotFoundError:
        pass
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--stamp", help="file touched after a successful run")
    ap.add_argument("idl", nargs="+", help="IDL files, in dependency order")
    args = ap.parse_args()
    known, files = {}, []
    try:
        for p in args.idl:
            files.append(parse(p, known))
    except IdlError as e:
        print(f"pendant_idlgen: {e}", file=sys.stderr)
        return 1
    inc = os.path.join(args.out, "include", "pendant", "msg")
    topics, px4_topics = [], []
    for f in files:
        write_if_changed(os.path.join(inc, f.stem + ".hpp"), gen_header(f, known))
        write_if_changed(os.path.join(args.out, f.stem + "_support.cpp"), gen_support(f, known))
        write_if_changed(os.path.join(args.out, f.stem + "_ops.cpp"), gen_ops(f))
        for v in ("cyclone", "fastdds"):
            hh, cc = gen_vendor(f, known, v)
            write_if_changed(os.path.join(args.out, v, f"{f.stem}_{v}.hpp"), hh)
            write_if_changed(os.path.join(args.out, v, f"{f.stem}_{v}.cpp"), cc)
        for d in f.decls:
            if isinstance(d, Struct) and d.topic:
                (topics if f.flavour is FLAVOURS[0] else px4_topics).append(f.flavour.qualified(d.name))
    allh = ["// Generated by idl/gen/pendant_idlgen.py. Do not edit.", "#pragma once\n", "#include <tuple>\n"]
    allh += [f'#include "pendant/msg/{f.stem}.hpp"' for f in files if f.flavour is FLAVOURS[0]]
    allh += ["\nnamespace pendant::msg {\n", "/// Every topic type, for tests and tools that iterate over all messages.",
             "using AllTopics = std::tuple<" + ", ".join(topics) + ">;\n", "}  // namespace pendant::msg"]
    write_if_changed(os.path.join(inc, "all.hpp"), "\n".join(allh) + "\n")
    # PX4's types (idl/px4) are not in all.hpp: their topic names depend on the vehicle (namespace,
    # version suffix). pendant/msg/px4_topics.hpp lists them.
    px4h = ["// Generated by idl/gen/pendant_idlgen.py. Do not edit.", "#pragma once\n", "#include <tuple>\n"]
    px4h += [f'#include "pendant/msg/{f.stem}.hpp"' for f in files if f.flavour is not FLAVOURS[0]]
    px4h += ["\nnamespace pendant::msg {\n", "/// PX4's topic types (idl/px4).",
             "using Px4Topics = std::tuple<" + ", ".join(px4_topics) + ">;\n", "}  // namespace pendant::msg"]
    write_if_changed(os.path.join(inc, "px4_topics.hpp"), "\n".join(px4h) + "\n")
    if args.stamp:
        with open(args.stamp, "w", encoding="utf-8") as fh:
            fh.write("ok\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
