//! No module of the workspace imports one that imports it back, and the
//! export layer's parts depend one way: the core on no front-end, neither
//! front-end on the other (issue "The exporter's inside").
//!
//! The graph is read from the sources: a Rust file is a module (`src/a/b.rs`
//! and `src/a/b/mod.rs` are `a::b`, `lib.rs` the root) and its arrows are the
//! `crate::`/`super::` paths it names, each to the longest module they reach;
//! a Python file of the `auv_fmu` package is a module and its arrows are its
//! `from .x import` / `from auv_fmu.x import` / `import auv_fmu.x`. A module's
//! own children (`pub mod x;`) are no arrow.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, ext, out);
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
}

/// `a::b` of `src/a/b.rs` or `src/a/b/mod.rs`; "" for lib.rs and main.rs.
fn rust_module(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        parts.pop();
    }
    parts.join("::")
}

/// Strip comments and string literals so that a path in a doc comment or a
/// message is no arrow.
fn code_only(source: &str) -> String {
    let mut out = String::with_capacity(source.len());
    for line in source.lines() {
        let line = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        let mut in_string = false;
        let mut escaped = false;
        for c in line.chars() {
            if in_string {
                match (escaped, c) {
                    (false, '\\') => escaped = true,
                    (false, '"') => in_string = false,
                    _ => escaped = false,
                }
            } else if c == '"' {
                in_string = true;
            } else {
                out.push(c);
            }
        }
        out.push('\n');
    }
    out
}

/// The module paths a Rust source names, resolved against `module` (for
/// `super::`) to absolute paths `a::b::c` (items included: the caller cuts
/// them to the longest known module).
fn rust_paths(module: &str, source: &str) -> Vec<Vec<String>> {
    let code = code_only(source);
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut i = 0;
    while i < bytes.len() {
        let starts = |w: &str| code[i..].starts_with(w) && (i == 0 || !ident(bytes[i - 1]));
        let (mut base, rest) = if starts("crate::") {
            (Vec::new(), i + "crate::".len())
        } else if starts("super::") {
            let mut base: Vec<String> = module.split("::").filter(|s| !s.is_empty()).map(String::from).collect();
            // `super` of a module (a mod.rs or a file) is its parent.
            base.pop();
            let mut j = i + "super::".len();
            while code[j..].starts_with("super::") {
                base.pop();
                j += "super::".len();
            }
            (base, j)
        } else {
            i += 1;
            continue;
        };
        // Read `a::b::{c, d::e}` — a brace group gives several paths.
        let mut j = rest;
        let mut segment = String::new();
        while j < bytes.len() && (ident(bytes[j]) || code[j..].starts_with("::")) {
            if code[j..].starts_with("::") {
                if !segment.is_empty() {
                    base.push(std::mem::take(&mut segment));
                }
                j += 2;
            } else {
                segment.push(bytes[j] as char);
                j += 1;
            }
        }
        if !segment.is_empty() {
            base.push(segment);
        }
        if j < bytes.len() && bytes[j] == b'{' {
            let end = code[j..].find('}').map(|k| j + k).unwrap_or(bytes.len());
            for item in code[j + 1..end].split(',') {
                let mut p = base.clone();
                p.extend(item.trim().split("::").map(|s| s.trim().to_string()).filter(|s| !s.is_empty()));
                out.push(p);
            }
        } else {
            out.push(base);
        }
        i = j.max(i + 1);
    }
    out
}

/// The module graph of one crate's src/.
fn rust_graph(src: &Path) -> Graph {
    let mut list = Vec::new();
    files(src, "rs", &mut list);
    let modules: BTreeSet<String> = list.iter().map(|f| rust_module(src, f)).collect();
    let mut graph = Graph::new();
    for f in &list {
        let module = rust_module(src, f);
        let source = std::fs::read_to_string(f).unwrap();
        let arrows = graph.entry(module.clone()).or_default();
        for path in rust_paths(&module, &source) {
            // The longest prefix that is a module of this crate.
            let target =
                (0..=path.len()).rev().map(|n| path[..n].join("::")).find(|m| modules.contains(m)).unwrap_or_default();
            // A module's own descendants and the root (re-exports, macros) are no arrow.
            let own_child = target.starts_with(&format!("{module}::")) || (module.is_empty() && !target.is_empty());
            if target != module && !target.is_empty() && !own_child {
                arrows.insert(target);
            }
        }
    }
    graph
}

/// The module graph of a Python package directory.
fn python_graph(package: &Path, name: &str) -> Graph {
    let mut list = Vec::new();
    files(package, "py", &mut list);
    let module_of = |f: &Path| f.file_stem().unwrap().to_string_lossy().into_owned();
    let modules: BTreeSet<String> = list.iter().map(|f| module_of(f)).collect();
    let mut graph = Graph::new();
    for f in &list {
        let module = module_of(f);
        let arrows = graph.entry(module.clone()).or_default();
        for line in std::fs::read_to_string(f).unwrap().lines() {
            let line = line.trim();
            let target = if let Some(rest) = line.strip_prefix("from .") {
                rest.split_whitespace().next().unwrap_or("").to_string()
            } else if let Some(rest) = line.strip_prefix(&format!("from {name}.")) {
                rest.split_whitespace().next().unwrap_or("").to_string()
            } else if let Some(rest) = line.strip_prefix(&format!("import {name}.")) {
                rest.split_whitespace().next().unwrap_or("").to_string()
            } else {
                continue;
            };
            let target = target.split('.').next().unwrap_or("").to_string();
            if modules.contains(&target) && target != module && target != "__init__" {
                arrows.insert(target);
            }
        }
    }
    graph
}

/// Every circle of the graph, as the strongly connected components with
/// more than one module (Tarjan's algorithm).
fn circles(graph: &Graph) -> Vec<Vec<String>> {
    struct Walk<'a> {
        graph: &'a Graph,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    fn visit<'a>(w: &mut Walk<'a>, v: &'a str) {
        let n = w.index.len();
        w.index.insert(v, n);
        w.low.insert(v, n);
        w.stack.push(v);
        w.on_stack.insert(v);
        let graph = w.graph;
        for t in graph.get(v).into_iter().flatten() {
            let t = t.as_str();
            if !w.index.contains_key(t) {
                visit(w, t);
                let low = w.low[v].min(w.low[t]);
                w.low.insert(v, low);
            } else if w.on_stack.contains(t) {
                let low = w.low[v].min(w.index[t]);
                w.low.insert(v, low);
            }
        }
        if w.low[v] == w.index[v] {
            let mut component = Vec::new();
            while let Some(x) = w.stack.pop() {
                w.on_stack.remove(x);
                component.push(x.to_string());
                if x == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                w.found.push(component);
            }
        }
    }
    let mut w = Walk {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !w.index.contains_key(v.as_str()) {
            visit(&mut w, v);
        }
    }
    w.found
}

/// The graph of the crate's top-level parts: a folder is one part.
fn by_part(graph: &Graph) -> Graph {
    let part = |m: &str| m.split("::").next().unwrap_or("").to_string();
    let mut parts = Graph::new();
    for (from, targets) in graph {
        let arrows = parts.entry(part(from)).or_default();
        arrows.extend(targets.iter().map(|t| part(t)).filter(|t| *t != part(from)));
    }
    parts
}

/// The workspace's crates with a src/ folder.
fn crates() -> Vec<PathBuf> {
    let root = workspace();
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let members = manifest.split("members = [").nth(1).unwrap().split(']').next().unwrap();
    members
        .split(',')
        .map(|m| m.trim().trim_matches('"'))
        .filter(|m| !m.is_empty())
        .map(|m| root.join(m).join("src"))
        .filter(|p| p.is_dir())
        .collect()
}

#[test]
fn no_crate_of_the_workspace_has_an_import_circle() {
    let crates = crates();
    assert!(crates.len() >= 10, "the workspace's members were not found: {crates:?}");
    let mut report = Vec::new();
    for src in &crates {
        let graph = rust_graph(src);
        // Files, and folders taken whole (`a::b` and `a::c` are part `a`).
        for circle in circles(&graph).into_iter().chain(circles(&by_part(&graph))) {
            report.push(format!("{}: {}", src.display(), circle.join(" <-> ")));
        }
    }
    assert!(report.is_empty(), "import circles:\n{}", report.join("\n"));
}

#[test]
fn the_python_package_has_no_import_circle() {
    let package = workspace().join("python/auv_fmu");
    let graph = python_graph(&package, "auv_fmu");
    assert!(graph.len() >= 10, "the package's modules were not found: {package:?}");
    assert_eq!(circles(&graph), Vec::<Vec<String>>::new());
}

#[test]
fn the_export_layer_depends_one_way() {
    let graph = rust_graph(&workspace().join("fmi-export/src"));
    let part = |m: &str| m.split("::").next().unwrap_or("").to_string();
    let mut wrong = Vec::new();
    for (from, targets) in &graph {
        for to in targets {
            let (a, b) = (part(from), part(to));
            if b == "test_model" {
                continue; // the unit tests' model
            }
            let allowed = match a.as_str() {
                // The core names no front-end and nothing built on it.
                "core" => b == "core",
                // The shims' shared helpers and the archive files sit on the core.
                "shim" | "files" => b == "core" || b == a,
                // A front-end uses the core, the shared helpers and files, not the other front-end.
                "fmi2" => !matches!(b.as_str(), "fmi3" | "describe"),
                "fmi3" => !matches!(b.as_str(), "fmi2" | "describe"),
                _ => true,
            };
            if !allowed {
                wrong.push(format!("{from} -> {to}"));
            }
        }
    }
    assert!(wrong.is_empty(), "arrows against the layering: {wrong:?}");
    // The graph was read: the front-ends do use the core.
    assert!(graph["fmi2::ffi"].iter().any(|t| t.starts_with("core::")), "{graph:?}");
    assert!(graph["fmi3::ffi"].iter().any(|t| t.starts_with("core::")), "{graph:?}");
}

#[test]
fn the_reader_sees_circles_and_paths() {
    let mut g = Graph::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    g.entry("c".into()).or_default().insert("a".into());
    g.entry("d".into()).or_default().insert("a".into());
    assert_eq!(circles(&g), vec![vec!["a".to_string(), "b".into(), "c".into()]]);
    let paths = rust_paths(
        "x::y",
        "use crate::a::{b, c::d};\nuse super::z::W; // crate::not_this\nlet s = \"crate::nor_this\";",
    );
    assert_eq!(
        paths,
        vec![
            vec!["a".to_string(), "b".into()],
            vec!["a".to_string(), "c".into(), "d".into()],
            vec!["x".to_string(), "z".into(), "W".into()]
        ]
    );
}
