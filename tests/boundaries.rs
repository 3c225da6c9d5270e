//! The boundaries ARCHITECTURE.md draws, checked against the code: the library without its front ends pulls in no
//! front-end crate (`cargo tree --no-default-features`), nothing outside `src/gpu/` names wgpu, and `output` and
//! `reference` do not reach into `gpu`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Crates only the front ends (features `live`, `bench`, `reference`, `hard-cases`, `cli`) may pull in.
const FRONT_END_CRATES: &[&str] = &[
    "egui",
    "egui-wgpu",
    "egui-winit",
    "winit",
    "plotters",
    "indicatif",
    "obvhs",
    "rayon",
    "nv-flip",
    "csv",
    "notify",
    "notify-debouncer-full",
    "clap",
    "env_logger",
    "anyhow",
];

/// The crate names `cargo tree -e normal` lists for the library, with or without its default features.
fn dependency_names(no_default_features: bool) -> Vec<String> {
    // Cargo sets `CARGO` for the processes it runs; a missing cargo is a failure, never a pass.
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let mut command = Command::new(&cargo);
    command.args(["tree", "-e", "normal", "--prefix", "none", "--manifest-path"]).arg(&manifest);
    if no_default_features {
        command.arg("--no-default-features");
    }
    let output = command.output().unwrap_or_else(|e| panic!("cannot run {}: {e}", Path::new(&cargo).display()));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "cargo tree failed: {}\n{stdout}", String::from_utf8_lossy(&output.stderr));
    let names: Vec<String> =
        stdout.lines().filter_map(|line| line.split_whitespace().next()).map(str::to_owned).collect();
    // Not vacuous: the tree has the crate itself and the GPU layer.
    for needed in ["pipewright", "wgpu", "naga"] {
        assert!(names.iter().any(|n| n == needed), "`cargo tree` lists no {needed}: {stdout}");
    }
    names
}

#[test]
fn the_library_without_default_features_pulls_in_no_front_end_crate() {
    let names = dependency_names(true);
    let found: Vec<&str> = FRONT_END_CRATES.iter().copied().filter(|c| names.iter().any(|n| n == c)).collect();
    assert!(found.is_empty(), "`cargo tree --no-default-features -e normal` lists front-end crates: {found:?}");
}

#[test]
fn the_default_features_do_pull_in_the_front_ends() {
    // The check above looks at names `cargo tree` prints; with the front ends on, those names are there.
    let names = dependency_names(false);
    for c in ["egui", "winit", "plotters", "indicatif", "nv-flip"] {
        assert!(names.iter().any(|n| n == c), "the default build lists no {c}");
    }
}

/// Every `.rs` file under `src/`, with its path relative to the crate root (forward slashes).
fn sources() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
        for entry in entries {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    walk(&root.join("src"), &mut files);
    assert!(files.len() > 50, "only {} source files under src/", files.len());
    files
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
            let relative = path.strip_prefix(root).expect("under the crate").to_string_lossy().replace('\\', "/");
            (relative, text)
        })
        .collect()
}

/// `file:line: text` for each line of the files `under` that contains `needle`.
fn lines_naming(needle: &str, select: impl Fn(&str) -> bool) -> Vec<String> {
    let mut hits = Vec::new();
    for (path, text) in sources().into_iter().filter(|(path, _)| select(path)) {
        for (i, line) in text.lines().enumerate() {
            if line.contains(needle) {
                hits.push(format!("{path}:{}: {}", i + 1, line.trim()));
            }
        }
    }
    hits
}

#[test]
fn nothing_outside_src_gpu_names_wgpu() {
    let inside = lines_naming("wgpu", |path| path.starts_with("src/gpu/"));
    assert!(!inside.is_empty(), "the check would see wgpu where it is: none found in src/gpu/");
    let outside = lines_naming("wgpu", |path| !path.starts_with("src/gpu/"));
    assert!(outside.is_empty(), "wgpu named outside src/gpu/:\n{}", outside.join("\n"));
}

#[test]
fn output_and_reference_do_not_reach_into_gpu() {
    let hits = lines_naming("gpu::", |path| path.starts_with("src/output/") || path.starts_with("src/reference/"));
    assert!(hits.is_empty(), "`output` or `reference` uses `gpu`:\n{}", hits.join("\n"));
}

/// The module graph of `src/` as the `use` lines and `crate::`/`super::` paths draw it: each file is a module
/// (`mod.rs` and `lib.rs` are their folder's), an edge is a path into another file, and a path through a `pub use`
/// re-export leads to the file that defines the name. `main.rs` (the binary) and inline `#[cfg(test)] mod` blocks
/// are left out; visibility paths (`pub(in crate::x)`) are not imports.
mod module_graph {
    use std::collections::{BTreeMap, BTreeSet};

    /// A module: its path below the crate root (`["graph", "plan"]`); the root is empty.
    pub type Module = Vec<String>;

    /// The module a source file under `src/` is, or `None` for the binary's root.
    pub fn module_of(path: &str) -> Option<Module> {
        let inner = path.strip_prefix("src/").expect("a path under src/").strip_suffix(".rs").expect("a .rs file");
        if inner == "main" || inner.starts_with("bin/") {
            return None;
        }
        let mut parts: Module = inner.split('/').map(str::to_owned).collect();
        if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
            parts.pop();
        }
        Some(parts)
    }

    /// `text` without comments and without the inline test module at its end.
    fn code(text: &str) -> String {
        // An inline test module (`#[cfg(test)]` then `mod tests {` or `pub(super) mod tests {`) ends the file's code.
        let inline_test = |at: &usize| {
            text[*at..].lines().nth(1).is_some_and(|l| l.ends_with('{') && l.split_whitespace().any(|w| w == "mod"))
        };
        let text = match text.match_indices("#[cfg(test)]").map(|(at, _)| at).find(inline_test) {
            Some(at) => &text[..at],
            None => text,
        };
        text.lines().map(|line| line.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
    }

    /// `a::{b, c::{d, e as f}}` → `a::b`, `a::c::d`, `a::c::e as f`.
    fn expand(tree: &str) -> Vec<String> {
        let tree = tree.trim();
        let Some(open) = tree.find('{') else { return vec![tree.to_owned()] };
        let close = tree.rfind('}').expect("a use tree's braces close");
        let (prefix, inner) = (&tree[..open], &tree[open + 1..close]);
        let (mut parts, mut current, mut depth) = (Vec::new(), String::new(), 0);
        for ch in inner.chars() {
            match ch {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(std::mem::take(&mut current));
                    continue;
                }
                _ => {}
            }
            current.push(ch);
        }
        parts.push(current);
        parts.iter().filter(|p| !p.trim().is_empty()).flat_map(|p| expand(p)).map(|p| format!("{prefix}{p}")).collect()
    }

    /// Every path the module's code names: `(re-exported, path)`.
    fn paths(text: &str) -> Vec<(bool, String)> {
        let code = code(text);
        let mut found = Vec::new();
        let mut rest = code.as_str();
        while let Some(at) = rest.find("use ") {
            let before = &rest[..at];
            let starts_word = before.chars().last().is_none_or(|c| !c.is_alphanumeric() && c != '_');
            let Some(end) = rest[at..].find(';') else { break };
            if starts_word {
                let public = before.rsplit('\n').next().unwrap_or("").trim_start().starts_with("pub");
                found.extend(expand(&rest[at + 4..at + end]).into_iter().map(|p| (public, p)));
            }
            rest = &rest[at + end + 1..];
        }
        for start in ["crate::", "super::"] {
            for (at, _) in code.match_indices(start) {
                let before = &code[..at];
                let prefixed = before.ends_with("::") || before.ends_with("in ");
                let inside_word = before.chars().last().is_some_and(|c| c.is_alphanumeric() || c == '_');
                if prefixed || inside_word {
                    continue;
                }
                let path: String =
                    code[at..].chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect();
                let path = path.trim_end_matches(':');
                // `super::{a, b}` is a `use` group, read above; a path must name something below its prefix.
                if path.split("::").all(|s| matches!(s, "crate" | "super" | "self")) {
                    continue;
                }
                found.push((false, path.to_owned()));
            }
        }
        found
    }

    /// The source files as modules with their text.
    pub struct Graph {
        modules: BTreeMap<Module, String>,
        /// Module → name → the path it re-exports.
        reexports: BTreeMap<Module, BTreeMap<String, Vec<String>>>,
        /// Module → the modules its paths lead to (never itself).
        pub edges: BTreeMap<Module, BTreeSet<Module>>,
    }

    impl Graph {
        pub fn new(sources: &[(String, String)]) -> Self {
            let modules: BTreeMap<Module, String> =
                sources.iter().filter_map(|(path, text)| Some((module_of(path)?, text.clone()))).collect();
            let mut graph = Self { modules, reexports: BTreeMap::new(), edges: BTreeMap::new() };
            let mut reexports = BTreeMap::new();
            for (module, text) in &graph.modules {
                for (_, path) in paths(text).into_iter().filter(|(public, _)| *public) {
                    let (path, alias) = match path.split_once(" as ") {
                        Some((p, a)) => (p.trim().to_owned(), Some(a.trim().to_owned())),
                        None => (path, None),
                    };
                    let Some(absolute) = graph.absolute(module, &path) else { continue };
                    let Some(name) = alias.or_else(|| absolute.last().cloned()) else { continue };
                    reexports.entry(module.clone()).or_insert_with(BTreeMap::new).insert(name, absolute);
                }
            }
            graph.reexports = reexports;
            let mut edges = BTreeMap::new();
            for (module, text) in &graph.modules {
                for (_, path) in paths(text) {
                    let path = path.split(" as ").next().unwrap_or("").trim().to_owned();
                    let Some(absolute) = graph.absolute(module, &path) else { continue };
                    let target = graph.resolve(&absolute, 0);
                    if &target != module {
                        edges.entry(module.clone()).or_insert_with(BTreeSet::new).insert(target);
                    }
                }
            }
            graph.edges = edges;
            graph
        }

        /// The modules' count.
        pub fn len(&self) -> usize {
            self.modules.len()
        }

        /// `path` as named from `module`, from the crate root; `None` for another crate's.
        fn absolute(&self, module: &Module, path: &str) -> Option<Vec<String>> {
            let segments: Vec<String> =
                path.split("::").map(str::trim).filter(|s| !s.is_empty() && *s != "*").map(str::to_owned).collect();
            let first = segments.first()?;
            let mut base = module.clone();
            let rest = match first.as_str() {
                "crate" => {
                    base.clear();
                    &segments[1..]
                }
                "self" => &segments[1..],
                "super" => {
                    let ups = segments.iter().take_while(|s| *s == "super").count();
                    base.truncate(base.len().saturating_sub(ups));
                    &segments[ups..]
                }
                child => {
                    let mut candidate = module.clone();
                    candidate.push(child.to_owned());
                    if !self.modules.contains_key(&candidate) {
                        return None;
                    }
                    &segments[..]
                }
            };
            base.extend(rest.iter().cloned());
            Some(base)
        }

        /// The file that defines what `path` names: its longest module prefix, through re-exports.
        fn resolve(&self, path: &[String], depth: usize) -> Module {
            for n in (0..=path.len()).rev() {
                let module = path[..n].to_vec();
                if self.modules.contains_key(&module) {
                    if let Some(target) = path.get(n).and_then(|name| self.reexports.get(&module)?.get(name))
                        && depth < 16
                        && target.as_slice() != path
                    {
                        let mut through = target.clone();
                        through.extend(path[n + 1..].iter().cloned());
                        return self.resolve(&through, depth + 1);
                    }
                    return module;
                }
            }
            Vec::new()
        }

        /// Every set of modules that reach one another (Tarjan's strongly connected components of more than one).
        pub fn cycles(&self) -> Vec<Vec<Module>> {
            struct State<'g> {
                graph: &'g Graph,
                index: BTreeMap<Module, usize>,
                low: BTreeMap<Module, usize>,
                stack: Vec<Module>,
                on_stack: BTreeSet<Module>,
                found: Vec<Vec<Module>>,
            }
            fn visit(s: &mut State, v: &Module) {
                let i = s.index.len();
                s.index.insert(v.clone(), i);
                s.low.insert(v.clone(), i);
                s.stack.push(v.clone());
                s.on_stack.insert(v.clone());
                for w in s.graph.edges.get(v).into_iter().flatten() {
                    if !s.index.contains_key(w) {
                        visit(s, w);
                        let low = s.low[v].min(s.low[w]);
                        s.low.insert(v.clone(), low);
                    } else if s.on_stack.contains(w) {
                        let low = s.low[v].min(s.index[w]);
                        s.low.insert(v.clone(), low);
                    }
                }
                if s.low[v] == s.index[v] {
                    let mut component = Vec::new();
                    while let Some(w) = s.stack.pop() {
                        s.on_stack.remove(&w);
                        let done = &w == v;
                        component.push(w);
                        if done {
                            break;
                        }
                    }
                    if component.len() > 1 {
                        component.sort();
                        s.found.push(component);
                    }
                }
            }
            let mut state = State {
                graph: self,
                index: BTreeMap::new(),
                low: BTreeMap::new(),
                stack: Vec::new(),
                on_stack: BTreeSet::new(),
                found: Vec::new(),
            };
            for module in self.modules.keys() {
                if !state.index.contains_key(module) {
                    visit(&mut state, module);
                }
            }
            state.found
        }

        /// `a::b -> c, d` for each module of `component`, naming only the edges inside it.
        pub fn describe(&self, component: &[Module]) -> String {
            let name = |m: &Module| if m.is_empty() { "crate".to_owned() } else { m.join("::") };
            component
                .iter()
                .map(|m| {
                    let inside: Vec<String> =
                        self.edges.get(m).into_iter().flatten().filter(|t| component.contains(t)).map(name).collect();
                    format!("  {} -> {}", name(m), inside.join(", "))
                })
                .collect::<Vec<_>>()
                .join("\n")
        }
    }
}

/// Cycles another branch removes: `live` belongs to the live-mode work (its reload ↔ session helpers move there).
/// Each entry is the exact set of modules; a cycle that grows past it fails.
const KNOWN_CYCLES: &[&[&str]] = &[];

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let graph = module_graph::Graph::new(&sources());
    // Not vacuous: the graph has the modules and the edges the crate is made of.
    assert!(graph.len() > 50, "only {} modules", graph.len());
    let to = |from: &[&str], to: &[&str]| {
        let (from, to): (Vec<String>, Vec<String>) =
            (from.iter().map(|s| s.to_string()).collect(), to.iter().map(|s| s.to_string()).collect());
        graph.edges.get(&from).is_some_and(|targets| targets.contains(&to))
    };
    assert!(to(&["graph", "schedule"], &["graph", "plan"]), "the graph misses graph::schedule -> graph::plan");
    assert!(to(&["gpu", "context"], &["limits"]), "the graph misses gpu::context -> limits (through a re-export?)");
    let cycles: Vec<String> = graph
        .cycles()
        .into_iter()
        .filter(|c| {
            let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
            !KNOWN_CYCLES
                .iter()
                .any(|known| known.len() == names.len() && known.iter().all(|k| names.contains(&k.to_string())))
        })
        .map(|c| graph.describe(&c))
        .collect();
    assert!(cycles.is_empty(), "modules that import each other (directly or through others):\n{}", cycles.join("\n\n"));
}

#[test]
fn the_cycle_check_sees_a_back_import() {
    // A deliberate back-import between two files that otherwise form a line: the check must report it.
    let files = |back: bool| {
        let mut files = vec![
            ("src/lib.rs".to_owned(), "mod a;\nmod b;\n".to_owned()),
            ("src/a/mod.rs".to_owned(), "mod x;\npub use x::Thing;\n".to_owned()),
            ("src/a/x.rs".to_owned(), "use crate::b::{Other, more::{Deep as D}};\npub struct Thing;\n".to_owned()),
            ("src/b/mod.rs".to_owned(), "pub mod more;\npub struct Other;\n".to_owned()),
            ("src/b/more.rs".to_owned(), "pub struct Deep;\n".to_owned()),
        ];
        if back {
            files[4].1.push_str("fn f() -> super::super::a::Thing { todo!() }\n");
        }
        files
    };
    assert!(module_graph::Graph::new(&files(false)).cycles().is_empty(), "a line of imports reported as a cycle");
    let cycles = module_graph::Graph::new(&files(true)).cycles();
    assert_eq!(cycles.len(), 1, "the back-import b::more -> a::x (through a's re-export) is not seen: {cycles:?}");
}

/// ARCHITECTURE.md's "may use" column for every top-level module of `src/` (`crate` is `lib.rs`: `Error`,
/// `Pipeline`, `load`, `Renderer`). Only the crate's own modules are listed; crates are checked above.
const MAY_USE: &[(&str, &[&str])] = &[
    ("crate", &["diag", "gpu", "graph", "mesh", "texture_data"]),
    ("diag", &[]),
    ("fsio", &["diag"]),
    ("limits", &[]),
    ("process", &[]),
    ("mesh", &["fsio"]),
    ("spec", &["diag", "fsio", "mesh"]),
    ("shader", &["diag", "process", "spec"]),
    ("graph", &["diag", "limits", "shader", "spec"]),
    ("scene", &["diag", "fsio", "limits", "mesh", "spec"]),
    ("texture_data", &["spec"]),
    ("gpu", &["graph", "limits", "mesh", "process", "scene", "shader", "spec", "texture_data"]),
    ("output", &["fsio", "spec", "texture_data"]),
    ("request", &["diag", "spec"]),
    ("readout", &["crate", "gpu", "graph", "output", "request"]),
    ("probe", &["crate", "gpu", "graph", "shader", "spec"]),
    ("check", &["crate", "diag", "graph", "limits", "mesh"]),
    ("scaffold", &["crate"]),
    ("reference", &["fsio", "output", "scene", "spec"]),
    ("bench", &["crate", "fsio", "gpu", "graph", "output", "process", "reference", "scene", "spec", "texture_data"]),
    ("hard_cases", &["bench", "crate", "fsio", "gpu", "graph", "output", "scene", "spec", "texture_data"]),
    ("live", &["crate", "diag", "fsio", "gpu", "graph", "output", "probe", "process", "scene", "spec", "texture_data"]),
];

#[test]
fn every_module_uses_only_what_architecture_md_allows() {
    let graph = module_graph::Graph::new(&sources());
    let top = |m: &Vec<String>| m.first().cloned().unwrap_or_else(|| "crate".to_owned());
    let mut used: std::collections::BTreeMap<String, std::collections::BTreeSet<String>> = Default::default();
    for (from, targets) in &graph.edges {
        used.entry(top(from)).or_default();
        for to in targets.iter().filter(|to| top(to) != top(from)) {
            used.entry(top(from)).or_default().insert(top(to));
        }
    }
    // Not vacuous: the modules are there, and so are arrows the table allows.
    assert!(used.get("gpu").is_some_and(|u| u.contains("graph")), "no gpu -> graph arrow found: {used:?}");
    let mut wrong = Vec::new();
    for (module, uses) in &used {
        let Some((_, allowed)) = MAY_USE.iter().find(|(m, _)| m == module) else {
            wrong.push(format!("{module} has no row in MAY_USE (and ARCHITECTURE.md)"));
            continue;
        };
        for to in uses.iter().filter(|to| !allowed.contains(&to.as_str())) {
            wrong.push(format!("{module} uses {to}, which its row does not allow"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
