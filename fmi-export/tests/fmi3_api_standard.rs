//! The one list of the FMI 3.0 C API (`fmi_export::fmi3::api`) against the
//! standard's headers: fmi3FunctionTypes.h, fmi3Functions.h and
//! fmi3PlatformTypes.h of FMI 3.0, vendored unchanged (with their license)
//! in `fmi3-headers/`. Every function type of fmi3FunctionTypes.h is in the
//! list with the same parameter types in the same order and the same return
//! type, the list has no other function, fmi3Functions.h declares exactly
//! the list, and every type the list names is the header's type of that name
//! (size, signedness, pointer, callback signature).

use fmi_export::fmi3::api::FUNCTIONS;
use fmi_export::fmi3::types::*;
use std::any::type_name;
use std::collections::BTreeMap;

const FUNCTION_TYPES_H: &str = include_str!("fmi3-headers/fmi3FunctionTypes.h");
const FUNCTIONS_H: &str = include_str!("fmi3-headers/fmi3Functions.h");
const PLATFORM_TYPES_H: &str = include_str!("fmi3-headers/fmi3PlatformTypes.h");

/// A signature as the list spells it: parameter types and return type, each
/// without white space (`*const fmi3ValueReference` -> `*constfmi3ValueReference`).
type Signature = (Vec<String>, String);

fn squeeze(s: &str) -> String {
    s.split_whitespace().collect()
}

/// The C code of a header: no comments, no preprocessor lines.
fn code(header: &str) -> String {
    let mut out = String::new();
    let mut rest = header;
    while let Some(i) = rest.find("/*") {
        out.push_str(&rest[..i]);
        rest = &rest[i + 2..];
        rest = &rest[rest.find("*/").expect("unterminated comment") + 2..];
    }
    out.push_str(rest);
    out.lines().filter(|l| !l.trim_start().starts_with('#')).map(|l| format!("{l}\n")).collect()
}

/// The statements `typedef ...;` of a header, without `typedef` and `;`
/// (the first one follows `extern "C" {`).
fn typedefs(header: &str) -> Vec<String> {
    code(header).split(';').filter_map(|s| s.find("typedef ").map(|i| s[i + 8..].trim().to_string())).collect()
}

/// The C type of a declaration `[const] T [*] [name][[]]` in the list's
/// Rust spelling: `*const T` / `*mut T` for a pointer or array, `usize` for
/// size_t, `fmi3Char` for char (fmi3PlatformTypes.h: `typedef char fmi3Char`),
/// `()` for void.
fn rust_spelling(declaration: &str, named: bool) -> String {
    let spaced = declaration.replace('*', " * ").replace("[]", " [] ");
    let mut tokens: Vec<&str> = spaced.split_whitespace().collect();
    if named {
        let name = tokens.iter().rposition(|t| t.chars().all(|c| c.is_alphanumeric() || c == '_'));
        tokens.remove(name.unwrap_or_else(|| panic!("no parameter name in {declaration:?}")));
    }
    let pointer = tokens.iter().any(|t| *t == "*" || *t == "[]");
    let constant = tokens.contains(&"const");
    let base: Vec<&str> = tokens.into_iter().filter(|t| !matches!(*t, "*" | "[]" | "const")).collect();
    assert_eq!(base.len(), 1, "one base type expected in {declaration:?}");
    let base = match base[0] {
        "size_t" => "usize",
        "char" => "fmi3Char",
        "void" => "()",
        other => other,
    };
    match (pointer, constant) {
        (false, _) => base.to_string(),
        (true, true) => format!("*const{base}"),
        (true, false) => format!("*mut{base}"),
    }
}

/// The parameters of `( ... )`: `void` or nothing is none.
fn parameters(list: &str) -> Vec<&str> {
    let list = list.trim();
    if list.is_empty() || list == "void" {
        return Vec::new();
    }
    list.split(',').map(str::trim).collect()
}

/// Every `typedef RET fmi3NameTYPE(PARAMS)` of fmi3FunctionTypes.h, by function name.
fn standard_functions() -> BTreeMap<String, Signature> {
    let mut out = BTreeMap::new();
    for t in typedefs(FUNCTION_TYPES_H) {
        // Enums and callback pointer types are not functions of the API.
        if t.contains('{') || t.contains("(*") {
            continue;
        }
        let open = t.find('(').unwrap_or_else(|| panic!("not a function type: {t}"));
        let head: Vec<&str> = t[..open].split_whitespace().collect();
        let (name, returns) = head.split_last().unwrap();
        let name = name.strip_suffix("TYPE").unwrap_or_else(|| panic!("{name} does not end in TYPE"));
        let close = t.rfind(')').unwrap();
        let params = parameters(&t[open + 1..close]).into_iter().map(|p| rust_spelling(p, true)).collect();
        let previous = out.insert(name.to_string(), (params, rust_spelling(&returns.join(" "), false)));
        assert!(previous.is_none(), "{name} twice in fmi3FunctionTypes.h");
    }
    out
}

fn listed_functions() -> BTreeMap<String, Signature> {
    FUNCTIONS
        .iter()
        .map(|f| (f.name.to_string(), (f.parameters.iter().map(|p| squeeze(p)).collect(), squeeze(f.returns))))
        .collect()
}

#[test]
fn the_fmi3_headers_are_read() {
    // The parser itself: the standard's 75 function types, two of them known in full.
    let standard = standard_functions();
    assert_eq!(standard.len(), 75, "{:?}", standard.keys());
    assert_eq!(standard["fmi3GetVersion"], (vec![], "*constfmi3Char".to_string()));
    let get_binary = ["fmi3Instance", "*constfmi3ValueReference", "usize", "*mutusize", "*mutfmi3Binary", "usize"];
    assert_eq!(standard["fmi3GetBinary"], (get_binary.map(String::from).to_vec(), "fmi3Status".to_string()));
}

#[test]
fn every_fmi3_function_type_of_the_standard_is_listed_with_its_signature() {
    let (standard, listed) = (standard_functions(), listed_functions());
    let mut wrong = Vec::new();
    for (name, (params, returns)) in &standard {
        match listed.get(name) {
            None => wrong.push(format!("{name}: in fmi3FunctionTypes.h, not in the list")),
            Some((p, _)) if p.len() != params.len() => {
                wrong.push(format!("{name}: {} parameters in the list, {} in the standard", p.len(), params.len()))
            }
            Some((p, r)) => {
                for (k, (ours, theirs)) in p.iter().zip(params).enumerate() {
                    if ours != theirs {
                        wrong.push(format!("{name}: parameter {k} is {ours} in the list, {theirs} in the standard"));
                    }
                }
                if r != returns {
                    wrong.push(format!("{name}: returns {r} in the list, {returns} in the standard"));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "the list differs from fmi3FunctionTypes.h:\n{}", wrong.join("\n"));
}

#[test]
fn the_fmi3_list_has_no_function_the_standard_lacks() {
    let standard = standard_functions();
    let extra: Vec<&str> = FUNCTIONS.iter().map(|f| f.name).filter(|n| !standard.contains_key(*n)).collect();
    assert!(extra.is_empty(), "listed but not in fmi3FunctionTypes.h: {extra:?}");
}

#[test]
fn fmi3_functions_h_declares_exactly_the_list() {
    // `FMI3_Export fmi3NameTYPE fmi3Name;`
    let mut declared = Vec::new();
    let functions_h = code(FUNCTIONS_H);
    for statement in functions_h.split(';') {
        let tokens: Vec<&str> = statement.split_whitespace().collect();
        if let [.., "FMI3_Export", ty, name] = tokens[..] {
            assert_eq!(ty.strip_suffix("TYPE"), Some(name), "{statement}");
            declared.push(name);
        }
    }
    let mut listed: Vec<&str> = FUNCTIONS.iter().map(|f| f.name).collect();
    declared.sort_unstable();
    listed.sort_unstable();
    assert_eq!(listed, declared);
}

/// The Rust type behind every type name of the headers, as `type_name` prints it.
fn rust_types() -> BTreeMap<&'static str, &'static str> {
    macro_rules! types {
        ($($t:ident),* $(,)?) => { BTreeMap::from([$((stringify!($t), type_name::<$t>())),*]) };
    }
    types![
        fmi3Instance,
        fmi3InstanceEnvironment,
        fmi3FMUState,
        fmi3ValueReference,
        fmi3Float32,
        fmi3Float64,
        fmi3Int8,
        fmi3UInt8,
        fmi3Int16,
        fmi3UInt16,
        fmi3Int32,
        fmi3UInt32,
        fmi3Int64,
        fmi3UInt64,
        fmi3Boolean,
        fmi3Char,
        fmi3String,
        fmi3Byte,
        fmi3Binary,
        fmi3Clock,
        fmi3Status,
        fmi3DependencyKind,
        fmi3IntervalQualifier,
        fmi3LogMessageCallback,
        fmi3ClockUpdateCallback,
        fmi3IntermediateUpdateCallback,
        fmi3LockPreemptionCallback,
        fmi3UnlockPreemptionCallback,
    ]
}

/// What the C type `c` is in Rust (`type_name` spelling), `defined` giving
/// the headers' typedefs. C `bool` is taken as `u8` on purpose (types.rs:
/// a foreign byte other than 0 or 1 is then not undefined behaviour); an
/// enum is a C int.
fn expected(c: &str, defined: &BTreeMap<String, String>) -> String {
    let c = c.trim();
    if let Some(base) = c.strip_suffix('*') {
        return match base.trim().strip_prefix("const ") {
            Some(pointee) => format!("*const {}", expected(pointee, defined)),
            None => format!("*mut {}", expected(base, defined)),
        };
    }
    match c {
        "float" => "f32".into(),
        "double" => "f64".into(),
        "int8_t" | "int16_t" | "int32_t" | "int64_t" => format!("i{}", &c[3..c.len() - 2]),
        "uint8_t" | "uint16_t" | "uint32_t" | "uint64_t" => format!("u{}", &c[4..c.len() - 2]),
        "bool" => "u8".into(),
        "char" => type_name::<std::os::raw::c_char>().into(),
        "void" => type_name::<std::ffi::c_void>().into(),
        "size_t" => "usize".into(),
        "enum" => type_name::<std::os::raw::c_int>().into(),
        name => expected(defined.get(name).unwrap_or_else(|| panic!("type {name} is not defined")), defined),
    }
}

/// The typedefs of both type headers, name -> C type: `T`, `T*`, `const T*`,
/// `enum`, or for a callback `fn(T, ...)` (every callback returns void).
fn standard_types() -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for t in typedefs(PLATFORM_TYPES_H).into_iter().chain(typedefs(FUNCTION_TYPES_H)) {
        if let Some(body) = t.strip_prefix("enum") {
            out.insert(body[body.rfind('}').unwrap() + 1..].trim().to_string(), "enum".to_string());
        } else if let Some(ptr) = t.find("(*") {
            let close = ptr + t[ptr..].find(')').unwrap();
            let name = t[ptr + 2..close].trim().to_string();
            assert!(t[..ptr].trim() == "void", "{name} returns {}", &t[..ptr]);
            let rest = &t[close + 1..];
            let args = &rest[rest.find('(').unwrap() + 1..rest.rfind(')').unwrap()];
            let types: Vec<String> = parameters(args).iter().map(|p| strip_name(p)).collect();
            out.insert(name, format!("fn({})", types.join(", ")));
        } else if !t.contains('(') {
            let (ty, name) = t.rsplit_once(char::is_whitespace).unwrap();
            out.insert(name.to_string(), ty.split_whitespace().collect::<Vec<_>>().join(" "));
        }
    }
    out
}

/// `fmi3Boolean* earlyReturnRequested` -> `fmi3Boolean*`.
fn strip_name(p: &str) -> String {
    let spaced = p.replace('*', " * ");
    let mut tokens: Vec<&str> = spaced.split_whitespace().collect();
    tokens.pop();
    tokens.join(" ").replace(" *", "*")
}

#[test]
fn the_fmi3_types_the_list_names_are_the_standards() {
    let standard = standard_types();
    let ours = rust_types();
    let mut wrong = Vec::new();
    for (name, c) in &standard {
        let want = match c.strip_prefix("fn(").and_then(|a| a.strip_suffix(')')) {
            Some(args) => {
                let args: Vec<String> =
                    args.split(", ").filter(|a| !a.is_empty()).map(|a| expected(a, &standard)).collect();
                format!("core::option::Option<unsafe extern \"C\" fn({})>", args.join(", "))
            }
            None => expected(c, &standard),
        };
        match ours.get(name.as_str()) {
            None => wrong.push(format!("{name}: in the headers, no Rust type in fmi3::types")),
            Some(have) if *have != want => wrong.push(format!("{name}: {have} here, {want} in the standard ({c})")),
            Some(_) => {}
        }
    }
    assert!(wrong.is_empty(), "fmi3::types differs from the standard:\n{}", wrong.join("\n"));
    // Every name in the list's signatures is one of these types (or usize, ()).
    for f in FUNCTIONS {
        for t in f.parameters.iter().chain([&f.returns]) {
            let t = squeeze(t);
            let base = t.trim_start_matches("*const").trim_start_matches("*mut");
            assert!(
                ours.contains_key(base) || base == "usize" || base == "()",
                "{}: type {t} is not an FMI 3.0 type",
                f.name
            );
        }
    }
}
