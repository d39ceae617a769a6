#!/usr/bin/env python3
"""Rewrite variable-table rows to name each field once (issue 15, item 2): re-runnable on any model source.

    python3 scripts/field_rows.py FILE.rs...   (then `cargo fmt --all`)

- `|m| m.PATH, |m, v| m.PATH = v` (a getter and a setter of the same place, any variable names, across
  lines) becomes `field!(PATH)`;
- `t.independent(NAME, VR, UNIT, DESCRIPTION, |m| m.time)` loses its getter (the layer keeps time);
- a `pub const CASCADE_PARAMETERS: [&str; N] = [...]` list (fmu-controller) becomes a row group: each
  named row gets `.group(CASCADE)` and the list (with its `N_CASCADE_GAINS`) is removed;
- in the controller, the two table functions are laid out compactly (`#[rustfmt::skip]`): a row on one
  line when it fits in 120 columns, else its arguments over two or three lines.
Rows are never reordered; value references are not touched.
"""
import re
import sys

PAIR = re.compile(
    r"\|\s*(\w+)\s*\|\s*\1\s*\.\s*(?P<path>[\w.\[\]$]+)\s*,\s*\|\s*(\w+)\s*,\s*(\w+)\s*\|\s*\3\s*\.\s*(?P=path)\s*=\s*\4\b"
)
INDEPENDENT = re.compile(r"(\.independent\((?:\s*\"[^\"]*\"\s*,|\s*\d+\s*,){4})\s*\|\s*\w+\s*\|\s*\w+\.time\s*,?\s*\)")
CASCADE_LIST = re.compile(
    r"(?:///[^\n]*\n)*pub const CASCADE_PARAMETERS: \[&str; \w+\] = \[(?P<names>[^\]]*)\];\n(?:const N_CASCADE_GAINS: usize = \d+;\n)?"
)


def cascade_groups(src):
    m = CASCADE_LIST.search(src)
    if not m:
        return src
    names = re.findall(r'"([^"]+)"', m.group("names"))
    group = '/// The row group of the pitch cascade\'s parameters (its parameter set).\npub const CASCADE: &str = "cascade";\n'
    src = src[: m.start()] + ("" if "pub const CASCADE: &str" in src else group) + src[m.end():]
    for name in names:
        # The row's statement: from `t.<kind>(\n? "name"` to its `;` (outside strings).
        hit = re.search(r't\.\w+\(\s*"' + re.escape(name) + r'"', src)
        if not hit:
            sys.exit(f"CASCADE_PARAMETERS names '{name}', which has no row")
        stmt, _ = statements(src[hit.start():])
        end = hit.start() + len(stmt[0]) - 1
        if ".group(CASCADE)" not in stmt[0]:
            src = src[:end] + ".group(CASCADE)" + src[end:]
    return src


def statements(body):
    """Split a table function's body into statements (top-level `;`), keeping comments with the next one."""
    out, depth, cur, in_str, esc = [], 0, "", False, False
    for ch in body:
        cur += ch
        if in_str:
            esc = (ch == "\\") and not esc
            if ch == '"' and not esc:
                in_str = False
            continue
        if ch == '"':
            in_str = True
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == ";" and depth == 0:
            out.append(cur)
            cur = ""
    return out, cur


def squash(stmt):
    """One statement on as few lines as read well: joined, or `head(args` / description / `field).chain;`."""
    lines = [l.strip() for l in stmt.strip("\n").split("\n")]
    comments = [l for l in lines if l.startswith("//")]
    code = " ".join(l for l in lines if not l.startswith("//"))
    code = re.sub(r"\(\s+", "(", code)
    code = re.sub(r"\s+\)", ")", code)
    code = re.sub(r",\s*\)", ")", code)
    code = re.sub(r"\[\s+", "[", code)
    code = re.sub(r",\s*\]", "]", code)
    code = re.sub(r"\)\s+\.", ").", code)
    code = re.sub(r"  +", " ", code)
    code = re.sub(r"\|(\w+)\| \{ ([^{}]*) \}", r"|\1| \2", code)
    ind = " " * 8
    pre = "".join(ind + c + "\n" for c in comments)
    if len(ind) + len(code) <= 120 or not code.startswith("t."):
        return pre + ind + code + "\n"
    # Break before the description (the first long string) and, if needed, after it.
    m = re.match(r'(t\.\w+\((?:(?:"[^" ]*"|\d+|&\w+), )+)("(?:[^"\\]|\\.)*")(, .*)$', code)
    if not m:
        return pre + ind + code + "\n"
    head, desc, rest = m.groups()
    out = ind + head.rstrip() + "\n"
    if len(ind) + 4 + len(desc) + len(rest) <= 120:
        return pre + out + ind + "    " + desc + rest + "\n"
    last = rest[2:]
    if len(ind) + 4 + len(last) > 120 and ").initially(" in last:
        # The initial dependencies on a line of their own.
        k = last.index(").initially(") + 1
        deps = last[k:]
        if len(ind) + 4 + len(deps) > 120:
            # Names wrapped at 120 columns.
            head, items = deps.split("[", 1)
            items, tail = items.rsplit("]", 1)
            lines, cur = [], ind + "    " + head + "["
            for item in [x.strip() for x in items.split(",")]:
                if len(cur) + len(item) + 2 > 120:
                    lines.append(cur.rstrip())
                    cur = ind + "        "
                cur += item + ", "
            lines.append(cur.rstrip(", ") + "]" + tail)
            deps = "\n".join(lines).lstrip()
        last = last[:k] + "\n" + ind + "    " + deps
    return pre + out + ind + "    " + desc + ",\n" + ind + "    " + last + "\n"


def compact_tables(src):
    for fn in ["fn cascade_table(t: &mut Table<Self>) {", "fn variable_table() -> Vec<Variable<Self>> {"]:
        at = src.find(fn)
        if at < 0:
            continue
        line_start = src.rfind("\n", 0, at) + 1
        if "#[rustfmt::skip]" not in src[max(0, line_start - 40): line_start]:
            src = src[:line_start] + " " * (at - line_start) + "#[rustfmt::skip]\n" + src[line_start:]
            at += len(" " * (at - line_start) + "#[rustfmt::skip]\n")
        start = at + len(fn)
        depth, i = 1, start
        while depth:
            depth += {"{": 1, "}": -1}.get(src[i], 0)
            i += 1
        body = src[start: i - 1]
        stmts, tail = statements(body)
        new = "\n" + "".join(squash(s) for s in stmts) + ("\n" + " " * 8 + tail.strip() + "\n" if tail.strip() else "") + "    "
        src = src[:start] + new + src[i - 1:]
    return src


OLD_SET = """CASCADE_PARAMETERS
            .iter()
            .map(|name| match info.by_name(name).map(|v| &v.access) {
                Some(fmi_export::Access::Real { get, .. }) => (*name, ParameterValue::Real(get(&d))),
                _ => unreachable!("{name} is a Real parameter of the table"),
            })"""
NEW_SET = """info
            .variables()
            .iter()
            .filter(|v| v.group == Some(CASCADE))
            .map(|v| match v.access {
                fmi_export::Access::Real { get, .. } => (v.name, ParameterValue::Real(get(&d))),
                _ => unreachable!("{} is a Real parameter of the table", v.name),
            })"""


def imports(src):
    """`field` imported where a top-level `use fmi_export::{export_fmu, ...}` exists and rows use it."""
    if "field!(" in src and re.search(r"use fmi_export::\{[^}]*\bexport_fmu, (?!field)", src):
        src = re.sub(r"(use fmi_export::\{[^}]*?\bexport_fmu, )(?!field)", r"\1field, ", src, count=1)
    return src


def main(paths):
    for path in paths:
        src = open(path).read()
        new = PAIR.sub(lambda m: f"field!({m.group('path')})", src)
        new = INDEPENDENT.sub(lambda m: m.group(1).rstrip(",") + ")", new)
        new = cascade_groups(new).replace(OLD_SET, NEW_SET)
        new = imports(new)
        if "NnDepthController" in new and "fn cascade_table" in new:
            new = compact_tables(new)
        if new != src:
            open(path, "w").write(new)
            print(f"{path}: rewritten")


if __name__ == "__main__":
    main(sys.argv[1:])
