#!/usr/bin/env python3
"""ROS 2 .msg definitions to one DDS IDL file in ROS 2's naming, for Cyclone DDS's idlc.

Each message `<pkg>/<Type>` becomes `module <pkg> { module msg { module dds_ { @final struct
<Type>_ { ... }; }; }; };`, the type name ROS 2's middlewares put on the wire
(`<pkg>::msg::dds_::<Type>_`; rosidl_generator_dds_idl, rmw_cyclonedds_cpp's TypeSupport). The
field mapping is rosidl_adapter's msg -> IDL one: bool -> boolean, byte -> octet, char -> uint8,
float32 -> float, float64 -> double, string<=N -> string<N>, T[] -> sequence<T>, T[<=N] ->
sequence<T, N>, T[N] -> an array. Constants and default values do not reach the wire and are
left out. Field names that are IDL or C keywords get a trailing underscore (rosidl does the
same); names do not reach the wire of a @final type either.

With --definitions FILE it also writes a C++ header of each PKG/TYPE's full definition text as
rosbag2 stores it in a bag (rosbag2_cpp's LocalMessageDefinitionSource: the type's .msg text,
then for each type it uses, in sorted order and depth first, a line of 80 '=', "MSG: pkg/Type"
and that type's text).

usage: msg_to_idl.py --out FILE [--module-prefix P] [--definitions FILE] ROOT... -- PKG/TYPE...
  ROOT: a directory holding <pkg>/msg/<Type>.msg, or pkg=DIR for a package's msg directory.
  PKG/TYPE: the messages to emit; the ones they use are emitted first.
"""
import os
import re
import sys

PRIMITIVES = {
    "bool": "boolean", "byte": "octet", "char": "uint8",
    "int8": "int8", "uint8": "uint8", "int16": "int16", "uint16": "uint16",
    "int32": "int32", "uint32": "uint32", "int64": "int64", "uint64": "uint64",
    "float32": "float", "float64": "double", "string": "string", "wstring": "wstring",
}
KEYWORDS = set("""abstract any alias attribute bitfield bitmask bitset boolean case char component
connector const consumes context custom default double emits enum eventtype exception factory
false finder fixed float getraises getter home import in inout interface local long manages map
mirrorport module multiple native object octet oneway out primarykey private port porttype
provides public publishes raises readonly setraises setter sequence short string struct
supports switch true truncatable typedef typeid typename typeprefix unsigned union uses
valuebase valuetype void wchar wstring int8 uint8 int16 int32 int64 uint16 uint32 uint64
auto break continue do else extern for goto if int register return signed sizeof static
volatile while""".split())
FIELD = re.compile(r"^([A-Za-z][\w/]*)(<=\d+)?(\[(<=)?(\d*)\])?\s+([a-z][a-z0-9_]*)(\s+.*)?$")
CONSTANT = re.compile(r"^[A-Za-z][\w/]*\s+[A-Z][A-Z0-9_]*\s*=")


class MsgError(Exception):
    pass


def parse(path, pkg):
    """The fields of one .msg file: (type, bound, array, array_bound, is_upper_bound, name)."""
    fields = []
    with open(path, encoding="utf-8") as f:
        for n, raw in enumerate(f, 1):
            line = raw.split("#", 1)[0].strip()
            if not line or CONSTANT.match(line):
                continue
            m = FIELD.match(line)
            if not m:
                raise MsgError(f"{path}:{n}: not a field: {raw.strip()!r}")
            typ, sbound, arr, upper, size, name = m.group(1, 2, 3, 4, 5, 6)
            if typ not in PRIMITIVES:
                if "/" not in typ:
                    typ = f"{pkg}/{typ}"
                if typ.count("/") != 1:
                    raise MsgError(f"{path}:{n}: type {typ!r} is not <pkg>/<Type>")
            elif sbound and typ not in ("string", "wstring"):
                raise MsgError(f"{path}:{n}: only strings take a bound, not {typ!r}")
            fields.append((typ, sbound[2:] if sbound else None, bool(arr), size or None,
                           bool(upper), name))
    return fields


def find(roots, typ):
    pkg, name = typ.split("/")
    for root in roots:
        if "=" in root:
            rpkg, rdir = root.split("=", 1)
            if rpkg == pkg and os.path.isfile(os.path.join(rdir, name + ".msg")):
                return os.path.join(rdir, name + ".msg")
        else:
            p = os.path.join(root, pkg, "msg", name + ".msg")
            if os.path.isfile(p):
                return p
    raise MsgError(f"no definition of {typ} under {', '.join(roots)}")


def idl_type(typ, sbound, prefix):
    if typ in PRIMITIVES:
        t = PRIMITIVES[typ]
        return f"{t}<{sbound}>" if sbound else t
    pkg, name = typ.split("/")
    return f"::{prefix}{pkg}::msg::dds_::{name}_"


def main(argv):
    if "--out" not in argv or "--" not in argv:
        print(__doc__, file=sys.stderr)
        return 2
    out = argv[argv.index("--out") + 1]
    prefix = argv[argv.index("--module-prefix") + 1] if "--module-prefix" in argv else ""
    definitions = argv[argv.index("--definitions") + 1] if "--definitions" in argv else None
    head = argv[:argv.index("--")]
    skip = {i for i, a in enumerate(head) if a in ("--out", "--module-prefix", "--definitions")}
    roots = [a for i, a in enumerate(head) if i not in skip and i - 1 not in skip]
    wanted = argv[argv.index("--") + 1:]
    order, seen, defs = [], set(), {}

    def visit(typ, path):
        if typ in seen:
            if typ not in defs:
                raise MsgError(f"{typ} uses itself ({' -> '.join(path + [typ])})")
            return
        seen.add(typ)
        src = find(roots, typ)
        fields = parse(src, typ.split("/")[0])
        for f in fields:
            if f[0] not in PRIMITIVES:
                visit(f[0], path + [typ])
        defs[typ] = (src, fields)
        order.append(typ)

    for w in wanted:
        visit(w, [])
    lines = ["// Generated by apps/ros2/msg_to_idl.py from ROS 2 .msg files; do not edit.", ""]
    for typ in order:
        src, fields = defs[typ]
        pkg, name = typ.split("/")
        lines.append(f"// {typ} ({os.path.relpath(src)})")
        lines.append(f"module {prefix}{pkg} {{ module msg {{ module dds_ {{")
        lines.append(f"@final struct {name}_ {{")
        for typ_f, sbound, arr, size, upper, fname in fields:
            t = idl_type(typ_f, sbound, prefix)
            n = fname + "_" if fname in KEYWORDS else fname
            if arr and size and not upper:
                lines.append(f"  {t} {n}[{size}];")
            elif arr:
                lines.append(f"  sequence<{t}{', ' + size if size else ''}> {n};")
            else:
                lines.append(f"  {t} {n};")
        if not fields:  # an empty message has one uint8 on the wire (rosidl's structure_needs_at_least_one_member)
            lines.append("  uint8 structure_needs_at_least_one_member;")
        lines.append("};")
        lines.append("}; }; };")
        lines.append("")
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    os.replace(tmp, out)
    if definitions:
        write_definitions(definitions, roots, wanted, defs)
    return 0


def full_text(roots, typ, defs, seen):
    """rosbag2's concatenation of typ's definition and the ones it uses."""
    with open(defs[typ][0], encoding="utf-8") as f:
        text = f.read()
    deps = sorted({t for t, *_ in defs[typ][1] if t not in PRIMITIVES})
    for dep in deps:
        if dep in seen:
            continue
        seen.add(dep)
        text += "\n" + "=" * 80 + "\nMSG: " + dep + "\n" + full_text(roots, dep, defs, seen)
    return text


def write_definitions(path, roots, wanted, defs):
    lines = ["// Generated by apps/ros2/msg_to_idl.py: full message definitions as rosbag2",
             "// stores them; do not edit.", "#pragma once", "",
             "namespace proprio::ros2::definitions {", ""]
    for typ in wanted:
        pkg, name = typ.split("/")
        text = full_text(roots, typ, defs, {typ})
        lines.append(f"/// {pkg}/msg/{name}")
        lines.append(f'inline constexpr const char* k{pkg.title().replace("_", "")}{name} =')
        lines.append('    R"proprio_msg(' + text + ')proprio_msg";')
        lines.append("")
    lines.append("}  // namespace proprio::ros2::definitions")
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, path)


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except MsgError as e:
        print(f"msg_to_idl: {e}", file=sys.stderr)
        sys.exit(1)
