#!/usr/bin/env python3
"""Generates the topic-type table of idl/teleop.idl for the tools that handle any of our topics
(`teleop topic echo`, the recorder): for every struct with a @key member, its scoped name, its
idlc descriptor, its sample size and a function writing a sample as JSON; and the IDL text itself
(the `omgidl` schema a recording carries).

    idl_types.py IDL OUT.cpp

The IDL is the one fact: this reads the subset of OMG IDL that teleop.idl uses (modules, const,
typedef, enum, @appendable struct; members of the basic types, bounded strings, typedefs, nested
structs and enums, fixed one-dimensional arrays; @key) and fails, naming the line, on anything else.
The C layout it writes against is idlc's (module::Type -> module_Type, string<N> -> char[N + 1],
enum E { A } -> module_A), so the generated code compiles only if both agree.
"""
import re
import sys

BASIC = {
    "octet": "uint8", "boolean": "bool", "char": "char",
    "short": "int", "unsigned short": "int", "long": "int", "unsigned long": "int",
    "long long": "int", "unsigned long long": "int", "float": "real", "double": "real",
}


class IdlError(Exception):
    pass


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def parse(text):
    """{'typedefs': {name: (type, dims)}, 'enums': {name: [enumerators]}, 'structs': [(name, [members])],
    'modules': [...]} with scoped C names (teleop_msg_X); a member is (name, type, dims, key)."""
    typedefs, enums, structs, consts = {}, {}, [], {}
    scope = []
    lines = strip_comments(text).split("\n")
    tokens = []
    for no, line in enumerate(lines, 1):
        for t in re.findall(r"@\w+|<|>|\[|\]|\{|\}|;|,|=|::|\w+", line):
            tokens.append((t, no))
    i = 0

    def peek(k=0):
        return tokens[i + k][0] if i + k < len(tokens) else None

    def take(expected=None):
        nonlocal i
        if i >= len(tokens):
            raise IdlError("unexpected end of file")
        t, no = tokens[i]
        if expected is not None and t != expected:
            raise IdlError(f"line {no}: expected '{expected}', got '{t}'")
        i += 1
        return t

    def line():
        return tokens[min(i, len(tokens) - 1)][1]

    def c_name(name):
        return "_".join(scope + [name])

    def type_spec():
        t = take()
        if t in ("unsigned", "long") and peek() in ("long", "short"):
            t2 = take()
            if t == "unsigned" and t2 == "long" and peek() == "long":
                take()
                return ("basic", "unsigned long long")
            return ("basic", f"{t} {t2}")
        if t == "string":
            take("<")
            n = take()
            take(">")
            return ("string", int(consts.get(n, n)))
        if t in BASIC:
            return ("basic", t)
        name = c_name(t) if c_name(t) in typedefs or c_name(t) in enums or any(s[0] == c_name(t) for s in structs) else None
        if name is None:
            raise IdlError(f"line {line()}: unknown type '{t}'")
        return ("named", name)

    def dims():
        out = []
        while peek() == "[":
            take("[")
            n = take()
            out.append(int(consts.get(n, n)))
            take("]")
        return out

    while i < len(tokens):
        t = peek()
        if t == "module":
            take()
            scope.append(take())
            take("{")
        elif t == "}":
            take()
            take(";")
            if not scope:
                raise IdlError(f"line {line()}: '}}' without a module")
            scope.pop()
        elif t == "const":
            take()
            type_spec()
            name = take()
            take("=")
            consts[name] = take()
            take(";")
        elif t == "typedef":
            take()
            ts = type_spec()
            name = take()
            d = dims()
            take(";")
            typedefs[c_name(name)] = (ts, d)
        elif t == "enum":
            take()
            name = take()
            take("{")
            values = []
            while peek() != "}":
                values.append(take())
                if peek() == ",":
                    take()
            take("}")
            take(";")
            enums[c_name(name)] = values
        elif t in ("@appendable", "@final", "struct"):
            while peek() in ("@appendable", "@final"):
                take()
            take("struct")
            name = c_name(take())
            take("{")
            members = []
            while peek() != "}":
                key = False
                while peek() and peek().startswith("@"):
                    key = key or take() == "@key"
                ts = type_spec()
                mname = take()
                d = dims()
                take(";")
                members.append((mname, ts, d, key))
            take("}")
            take(";")
            structs.append((name, members))
        else:
            raise IdlError(f"line {tokens[i][1]}: unsupported IDL construct '{t}'")
    return {"typedefs": typedefs, "enums": enums, "structs": structs}


def emit_value(idl, ts, expr):
    """The C++ expression of the JSON of value `expr` of type `ts`."""
    kind, what = ts
    if kind == "basic":
        if what == "octet":
            return f"static_cast<unsigned>({expr})"
        if what == "char":
            return f"std::string(1, {expr})"
        return expr
    if kind == "string":
        return f"bounded_string({expr}, {what + 1})"
    if what in idl["enums"]:
        return f"enum_name_{what}({expr})"
    if what in idl["typedefs"]:
        base, d = idl["typedefs"][what]
        return emit_array(idl, base, d, expr) if d else emit_value(idl, base, expr)
    return f"to_json({expr})"  # a nested struct


def emit_array(idl, ts, d, expr):
    if len(d) != 1:
        raise IdlError(f"only one-dimensional arrays are supported ({expr})")
    if ts == ("basic", "octet") and d[0] > 64:  # a payload: its size, not its bytes
        return f'nlohmann::json("<{d[0]} bytes>")'
    item = emit_value(idl, ts, f"{expr}[k]")
    return f"[&] {{ nlohmann::json a = nlohmann::json::array(); for (std::size_t k = 0; k < {d[0]}; ++k) a.push_back({item}); return a; }}()"


def generate(idl_text, idl_file):
    idl = parse(idl_text)
    out = ["// Generated by tools/idl_codegen/idl_types.py from " + idl_file + ": do not edit.",
           "#include \"dds/topic_types.hpp\"", "", "#include <cstddef>", "#include <cstring>", "#include <string>", "",
           "#include <nlohmann/json.hpp>", "", "#include \"teleop.h\"", "",
           "namespace teleop::dds {", "namespace {", "",
           "std::string bounded_string(const char* s, std::size_t capacity) { return std::string(s, strnlen(s, capacity)); }", ""]
    for name, values in idl["enums"].items():
        prefix = name.rsplit("_", 1)[0]
        cases = " ".join(f"case {prefix}_{v}: return \"{v}\";" for v in values)
        out += [f"nlohmann::json enum_name_{name}({name} v) {{",
                f"  switch (v) {{ {cases} }}", "  return static_cast<int>(v);", "}", ""]
    for name, members in idl["structs"]:
        out.append(f"nlohmann::json to_json(const {name}& s);")
    out.append("")
    for name, members in idl["structs"]:
        out += [f"nlohmann::json to_json(const {name}& s) {{", "  nlohmann::json j = nlohmann::json::object();"]
        for mname, ts, d, _ in members:
            value = emit_array(idl, ts, d, f"s.{mname}") if d else emit_value(idl, ts, f"s.{mname}")
            out.append(f"  j[\"{mname}\"] = {value};")
        out += ["  return j;", "}", ""]
    out += ["}  // namespace", ""]
    # The topic types: the structs with a key.
    rows = []
    for name, members in idl["structs"]:
        if not any(m[3] for m in members):
            continue
        parts = name.split("_")
        # teleop_msg_JointState -> teleop::msg::JointState (modules are lower-case words here)
        idl_name = "::".join(parts[:2] + ["_".join(parts[2:])])
        stamp = (f"static_cast<std::ptrdiff_t>(offsetof({name}, source_time_ns))"
                 if any(m[0] == "source_time_ns" and m[1] == ("basic", "long long") and not m[2] for m in members) else "-1")
        rows.append(f"    {{\"{idl_name}\", &{name}_desc, sizeof({name}), "
                    f"[](const void* sample) {{ return to_json(*static_cast<const {name}*>(sample)); }}, {stamp}}},")
    text = idl_text.replace("\\", "\\\\").replace("\"", "\\\"").split("\n")
    out += ["const TopicType kTopicTypes[] = {"] + rows + ["};", "",
            "std::span<const TopicType> topic_types() { return kTopicTypes; }", "",
            "const char* const kIdlText ="] + [f"    \"{line}\\n\"" for line in text] + [";", "",
            "std::string_view idl_text() { return kIdlText; }", "", "}  // namespace teleop::dds", ""]
    return "\n".join(out)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    idl_file, out_file = argv[1], argv[2]
    with open(idl_file) as f:
        text = f.read()
    try:
        code = generate(text, idl_file)
    except IdlError as e:
        print(f"{idl_file}: {e}", file=sys.stderr)
        return 1
    with open(out_file, "w") as f:
        f.write(code)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
