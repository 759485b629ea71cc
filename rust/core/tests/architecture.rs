//! The core's modules form a chain: no module reaches, through `crate::`, `super::` or `self::`
//! paths, a module that reaches it back (docs/architecture.md). The Rust twin of
//! tests/test_architecture.py: it reads rust/core/src/**.rs, collects each file's references and
//! fails on a cycle among the top-level modules, or among the sibling modules of a folder module.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

type ModulePath = Vec<String>;

fn source_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = fs::read_dir(dir)
        .expect("read src")
        .map(|e| e.expect("dir entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            source_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module a file defines: src/lib.rs is the root, src/a/mod.rs and src/a.rs are `a`.
fn module_of(src: &Path, file: &Path) -> ModulePath {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: ModulePath = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The text without comments and without `#[cfg(test)] mod name { ... }` blocks (their `super`
/// is the file's module itself, and a test may reach anything).
fn code_of(text: &str) -> String {
    let mut code = String::with_capacity(text.len());
    for line in text.lines() {
        code.push_str(line.split("//").next().unwrap_or(""));
        code.push('\n');
    }
    while let Some(at) = code.find("#[cfg(test)]") {
        let rest = &code[at..];
        let Some(open) = rest.find('{') else { break };
        let is_module = rest[..open].contains("mod ");
        let mut depth = 0usize;
        let mut end = rest.len();
        for (i, ch) in rest.char_indices().skip(open) {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = i + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        let cut = if is_module { end } else { "#[cfg(test)]".len() };
        code.replace_range(at..at + cut, "");
    }
    code
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The paths of a use-tree or path expression starting at `s` (after a `crate::` or `super::`
/// prefix): `a::b`, `a::{b, c::d}`, `{a, b}`.
fn paths(s: &[char], i: &mut usize) -> Vec<ModulePath> {
    let skip_ws = |i: &mut usize| {
        while *i < s.len() && s[*i].is_whitespace() {
            *i += 1;
        }
    };
    skip_ws(i);
    if *i < s.len() && s[*i] == '{' {
        *i += 1;
        let mut all = Vec::new();
        loop {
            skip_ws(i);
            if *i >= s.len() || s[*i] == '}' {
                *i += 1;
                return all;
            }
            all.extend(paths(s, i));
            skip_ws(i);
            if *i < s.len() && s[*i] == ',' {
                *i += 1;
            }
        }
    }
    let start = *i;
    while *i < s.len() && is_ident(s[*i]) {
        *i += 1;
    }
    let ident: String = s[start..*i].iter().collect();
    if ident.is_empty() {
        return vec![Vec::new()];
    }
    if s.get(*i) == Some(&':') && s.get(*i + 1) == Some(&':') {
        *i += 2;
        return paths(s, i)
            .into_iter()
            .map(|mut p| {
                p.insert(0, ident.clone());
                p
            })
            .collect();
    }
    vec![vec![ident]]
}

/// Every path the code names through `crate::`, `super::` or `self::`, resolved from `module`.
fn references(code: &str, module: &ModulePath) -> Vec<ModulePath> {
    let s: Vec<char> = code.chars().collect();
    let mut found = Vec::new();
    let mut i = 0;
    while i < s.len() {
        if i > 0 && is_ident(s[i - 1]) || !is_ident(s[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i < s.len() && is_ident(s[i]) {
            i += 1;
        }
        let word: String = s[start..i].iter().collect();
        if !matches!(word.as_str(), "crate" | "super" | "self") || !s[i..].starts_with(&[':', ':'])
        {
            continue;
        }
        let mut base: ModulePath = match word.as_str() {
            "crate" => Vec::new(),
            "self" => module.clone(),
            _ => module[..module.len().saturating_sub(1)].to_vec(),
        };
        i += 2;
        // super::super::x
        while s[i..].starts_with(&['s', 'u', 'p', 'e', 'r', ':', ':']) {
            base.pop();
            i += 7;
        }
        for p in paths(&s, &mut i) {
            let mut full = base.clone();
            full.extend(p);
            found.push(full);
        }
    }
    found
}

struct Graph {
    /// For each parent module, the edges among its child modules.
    levels: BTreeMap<ModulePath, BTreeMap<String, BTreeSet<String>>>,
}

fn graph() -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    source_files(&src, &mut files);
    let modules: BTreeSet<ModulePath> = files.iter().map(|f| module_of(&src, f)).collect();
    // what the crate root re-exports (`crate::Ring` is `crate::ring::Ring`)
    let root = code_of(&fs::read_to_string(src.join("lib.rs")).expect("lib.rs"));
    let mut reexports: BTreeMap<String, ModulePath> = BTreeMap::new();
    for p in references(&root.replace("pub use ", "pub use crate::"), &Vec::new()) {
        if let Some(name) = p.last() {
            reexports.insert(name.clone(), p[..p.len() - 1].to_vec());
        }
    }
    let mut levels: BTreeMap<ModulePath, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for file in &files {
        let module = module_of(&src, file);
        let code = code_of(&fs::read_to_string(file).expect("read a source file"));
        for mut target in references(&code, &module) {
            if target.len() == 1 {
                if let Some(m) = reexports.get(&target[0]) {
                    target = m.clone();
                }
            }
            // the longest prefix that is a module of the crate
            while !target.is_empty() && !modules.contains(&target) {
                target.pop();
            }
            let common = module
                .iter()
                .zip(&target)
                .take_while(|(a, b)| a == b)
                .count();
            if common < module.len() && common < target.len() {
                levels
                    .entry(module[..common].to_vec())
                    .or_default()
                    .entry(module[common].clone())
                    .or_default()
                    .insert(target[common].clone());
            }
        }
    }
    Graph { levels }
}

/// Strongly connected components of more than one module (Tarjan).
fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct Walk<'e> {
        edges: &'e BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<String, usize>,
        low: BTreeMap<String, usize>,
        stack: Vec<String>,
        out: Vec<Vec<String>>,
    }
    fn visit(w: &mut Walk<'_>, v: &str) {
        let k = w.index.len();
        w.index.insert(v.to_string(), k);
        w.low.insert(v.to_string(), k);
        w.stack.push(v.to_string());
        for t in w.edges.get(v).into_iter().flatten() {
            if !w.index.contains_key(t) {
                visit(w, t);
                let l = w.low[v].min(w.low[t]);
                w.low.insert(v.to_string(), l);
            } else if w.stack.contains(t) {
                let l = w.low[v].min(w.index[t]);
                w.low.insert(v.to_string(), l);
            }
        }
        if w.low[v] == w.index[v] {
            let mut component = Vec::new();
            while let Some(t) = w.stack.pop() {
                let done = t == v;
                component.push(t);
                if done {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                w.out.push(component);
            }
        }
    }
    let mut w = Walk {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !w.index.contains_key(v) {
            visit(&mut w, v);
        }
    }
    w.out
}

/// One closed path through a component, from its first module back to it: `a -> b -> a`.
fn one_cycle(edges: &BTreeMap<String, BTreeSet<String>>, component: &[String]) -> Vec<String> {
    let start = &component[0];
    let mut previous: BTreeMap<&String, &String> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(v) = queue.pop_front() {
        for t in edges.get(v).into_iter().flatten() {
            if !component.contains(t) {
                continue;
            }
            if t == start {
                let mut back = Vec::new();
                let mut at = v;
                while at != start {
                    back.push(at.clone());
                    at = previous[at];
                }
                back.push(start.clone());
                back.reverse();
                back.push(start.clone());
                return back;
            }
            if !previous.contains_key(t) {
                previous.insert(t, v);
                queue.push_back(t);
            }
        }
    }
    component.to_vec()
}

#[test]
fn the_core_has_no_module_cycle() {
    let graph = graph();
    let mut problems = Vec::new();
    for (parent, edges) in &graph.levels {
        let prefix = if parent.is_empty() {
            "crate::".to_string()
        } else {
            format!("crate::{}::", parent.join("::"))
        };
        for component in cycles(edges) {
            let path: Vec<String> = one_cycle(edges, &component)
                .iter()
                .map(|m| format!("{prefix}{m}"))
                .collect();
            problems.push(path.join(" -> "));
        }
    }
    assert!(
        problems.is_empty(),
        "module cycle in the core (docs/architecture.md: the modules form a chain):\n  {}",
        problems.join("\n  ")
    );
}

#[test]
fn the_reader_sees_the_core_modules_and_their_references() {
    let graph = graph();
    let top = &graph.levels[&Vec::new()];
    // the batch runner reaches the ring, and the ring reaches nothing that reaches it back
    assert!(top["simulate"].contains("ring"), "{top:?}");
    assert!(!top.get("ring").is_some_and(|t| t.contains("simulate")));
    // inside a folder module, the edges among its files (`super::`): the lane loop reaches the
    // group shared with the modal kernel
    let simulate = &graph.levels[&vec!["simulate".to_string()]];
    assert!(simulate["lanes"].contains("lane_batch"), "{simulate:?}");
    let edges = BTreeMap::from([
        ("a".to_string(), BTreeSet::from(["b".to_string()])),
        ("b".to_string(), BTreeSet::from(["c".to_string()])),
        ("c".to_string(), BTreeSet::from(["a".to_string()])),
    ]);
    let found = cycles(&edges);
    assert_eq!(found, vec![vec!["a", "b", "c"]]);
    assert_eq!(one_cycle(&edges, &found[0]), ["a", "b", "c", "a"]);
    let code = "use crate::{a::{B, c::D}, e};\nfn f() { super::g::h(); }";
    let refs = references(code, &vec!["x".to_string(), "y".to_string()]);
    assert_eq!(
        refs,
        [
            vec!["a", "B"],
            vec!["a", "c", "D"],
            vec!["e"],
            vec!["x", "g", "h"]
        ]
    );
}
