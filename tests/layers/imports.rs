//! Which module of the crate imports which, read from the source at file granularity (a file is
//! a module: `src/bench/qa.rs` is `bench::qa`, `src/bench/mod.rs` is `bench`), for the test that
//! forbids import circles. A dependency is a path the code writes, in a `use` or inline:
//! `crate::…`, `super::…`, `self::…`, or a name that is a child module or a module a `use`
//! brought in (`use crate::dataset;` then `dataset::load`). A path is taken to the longest prefix
//! that is a module file, through re-exports (`crate::bench::Method` is `bench::methods`, where
//! `bench` re-exports it from), so a `pub use` of a module's own child is its face, not a use.
//! Comments, string literals and `pub(in …)` are not read; `mod x;` declares, it does not import.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::Path;

type Module = Vec<String>;

/// A source file's module (`src/` stripped from `relative`); `None` for the binary's `main.rs`
/// and for `tests.rs` files (test modules may reach anywhere).
pub fn module_of(relative: &Path) -> Option<Module> {
    let mut parts: Vec<String> = relative.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop()?.strip_suffix(".rs")?.to_string();
    match last.as_str() {
        "main" | "tests" => return None,
        "lib" if parts.is_empty() => {}
        "mod" => {}
        _ => parts.push(last),
    }
    Some(parts)
}

pub fn name(module: &[String]) -> String {
    if module.is_empty() { "crate".into() } else { module.join("::") }
}

/// Rust code without its comments and with its string and character literals emptied, so that
/// neither a doc comment nor a message naming a path counts as an import.
fn code_only(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let at = |j: usize| chars.get(j).copied().unwrap_or('\0');
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < chars.len() {
        let word_before = i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
        match chars[i] {
            '/' if at(i + 1) == '/' => {
                while i < chars.len() && chars[i] != '\n' {
                    i += 1;
                }
            }
            '/' if at(i + 1) == '*' => {
                let mut depth = 0;
                while i < chars.len() {
                    if chars[i] == '/' && at(i + 1) == '*' {
                        depth += 1;
                        i += 2;
                    } else if chars[i] == '*' && at(i + 1) == '/' {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
                out.push(' ');
            }
            // A raw string: r"…", r#"…"#.
            'r' if !word_before && (at(i + 1) == '"' || at(i + 1) == '#' && matches!(at(i + 2), '"' | '#')) => {
                let hashes = (1..).take_while(|&k| at(i + k) == '#').count();
                i += 2 + hashes;
                while i < chars.len() && !(chars[i] == '"' && (1..=hashes).all(|k| at(i + k) == '#')) {
                    i += 1;
                }
                i += 1 + hashes;
                out.push_str("\"\"");
            }
            '"' => {
                i += 1;
                while i < chars.len() && chars[i] != '"' {
                    i += if chars[i] == '\\' { 2 } else { 1 };
                }
                i += 1;
                out.push_str("\"\"");
            }
            // A character literal ('a', '\n', '\''), not a lifetime ('a).
            '\'' if at(i + 1) == '\\' || at(i + 2) == '\'' => {
                // The opening quote and the character (or the backslash and the one it escapes).
                i += if at(i + 1) == '\\' { 3 } else { 2 };
                while i < chars.len() && chars[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push_str("' '");
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    // `pub(in crate::x)` says who may see an item, not what it uses.
    while let Some(start) = out.find("pub(in ") {
        let end = out[start..].find(')').map_or(out.len(), |e| start + e + 1);
        out.replace_range(start..end, "pub");
    }
    out
}

/// The paths a `use` tree names, each with the name it brings into scope: `crate::a::{b, c::d as
/// e, self}` is `crate::a::b` (b), `crate::a::c::d` (e) and `crate::a` (a). Globs bring no name.
fn use_leaves(tree: &str) -> Vec<(Module, String)> {
    fn segments(text: &str) -> impl Iterator<Item = String> + '_ {
        text.split("::").map(str::trim).filter(|s| !s.is_empty()).map(String::from)
    }
    fn expand(tree: &str, prefix: &[String], out: &mut Vec<(Module, String)>) {
        let tree = tree.trim();
        if let Some(open) = tree.find('{') {
            let mut base = prefix.to_vec();
            base.extend(segments(&tree[..open]));
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            let (mut depth, mut start) = (0, 0);
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        expand(&inner[start..i], &base, out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            expand(&inner[start..], &base, out);
            return;
        }
        let (path, alias) = match tree.split_once(" as ") {
            Some((p, a)) => (p, Some(a.trim())),
            None => (tree, None),
        };
        let mut full = prefix.to_vec();
        full.extend(segments(path));
        if full.last().is_some_and(|s| s == "self") {
            full.pop();
        }
        match full.last().cloned() {
            Some(last) if last != "*" => {
                let name = alias.unwrap_or(&last).to_string();
                out.push((full, name));
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    expand(tree, &[], &mut out);
    out
}

/// What one file's code names: its `use` declarations (whether each is a `pub` re-export, and
/// its leaves) and the other paths it writes.
struct Written {
    uses: Vec<(bool, Vec<(Module, String)>)>,
    paths: Vec<Module>,
}

fn read(text: &str) -> Written {
    let text = code_only(text);
    let bytes = text.as_bytes();
    let starts_word =
        |i: usize| i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || matches!(bytes[i - 1], b'_' | b':'));
    let mut written = Written { uses: Vec::new(), paths: Vec::new() };
    let mut i = 0;
    while i < bytes.len() {
        if !(bytes[i].is_ascii_lowercase() || bytes[i] == b'_') || !starts_word(i) {
            i += 1;
            continue;
        }
        if text[i..].starts_with("use ") {
            let end = text[i..].find(';').map_or(text.len(), |e| i + e);
            let before = text[..i].trim_end();
            let public = before.ends_with("pub") || before.ends_with(')') && before.rsplit("pub(").count() > 1;
            written.uses.push((public, use_leaves(&text[i + 4..end])));
            i = end;
            continue;
        }
        let len =
            text[i..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')).unwrap_or(text.len() - i);
        let path = &text[i..i + len];
        if path.contains("::") {
            written.paths.push(path.split("::").filter(|s| !s.is_empty()).map(String::from).collect());
        }
        i += len;
    }
    written
}

/// The crate's modules and, for each, the modules its code imports.
pub struct Graph {
    imports: BTreeMap<Module, BTreeSet<Module>>,
}

/// Where paths lead: the module files, and what each module re-exports (name → path).
struct Resolver<'a> {
    modules: BTreeSet<Module>,
    reexports: BTreeMap<Module, BTreeMap<&'a str, &'a Module>>,
}

impl Resolver<'_> {
    fn child(&self, of: &[String], name: &str) -> Option<Module> {
        let mut child = of.to_vec();
        child.push(name.to_string());
        self.modules.contains(&child).then_some(child)
    }

    /// The module file the path `path`, written in `from`, leads to; `scope` says what a first
    /// segment other than `crate`, `self` and `super` stands for. `None` when it leads out of
    /// the crate (another crate, a local name).
    fn resolve(&self, path: &[String], from: &[String], scope: &dyn Fn(&str) -> Option<Module>) -> Option<Module> {
        self.resolve_within(path, from, scope, 0)
    }

    fn resolve_within(
        &self,
        path: &[String],
        from: &[String],
        scope: &dyn Fn(&str) -> Option<Module>,
        depth: usize,
    ) -> Option<Module> {
        let (mut at, rest) = match path.first()?.as_str() {
            "crate" => (Vec::new(), &path[1..]),
            "self" => (from.to_vec(), &path[1..]),
            "super" => {
                let up = path.iter().take_while(|s| *s == "super").count();
                (from[..from.len().checked_sub(up)?].to_vec(), &path[up..])
            }
            first => (scope(first)?, &path[1..]),
        };
        for (k, segment) in rest.iter().enumerate() {
            if let Some(child) = self.child(&at, segment) {
                at = child;
                continue;
            }
            // A name the module re-exports: followed to where it comes from.
            let Some(&target) = self.reexports.get(&at).and_then(|r| r.get(segment.as_str())) else { break };
            if depth > 8 {
                break;
            }
            let mut through = target.clone();
            through.extend(rest[k + 1..].iter().cloned());
            let owner = at.clone();
            let children = |name: &str| self.child(&owner, name);
            return self.resolve_within(&through, &owner, &children, depth + 1).or(Some(at));
        }
        Some(at)
    }
}

impl Graph {
    /// The graph of `files`: each module with its code (test modules cut off).
    pub fn new(files: &[(Module, String)]) -> Graph {
        let written: BTreeMap<Module, Written> = files.iter().map(|(m, text)| (m.clone(), read(text))).collect();
        let resolver = Resolver {
            modules: written.keys().cloned().collect(),
            reexports: written
                .iter()
                .map(|(m, w)| {
                    let public = w.uses.iter().filter(|(public, _)| *public).flat_map(|(_, leaves)| leaves);
                    (m.clone(), public.map(|(path, name)| (name.as_str(), path)).collect())
                })
                .collect(),
        };
        let mut imports = BTreeMap::new();
        for (module, w) in &written {
            let child = |name: &str| resolver.child(module, name);
            // Names a `use` brings in that stand for a whole module (`use crate::dataset;`).
            let mut brought: BTreeMap<&str, Module> = BTreeMap::new();
            for (path, name) in w.uses.iter().flat_map(|(_, leaves)| leaves) {
                if let Some(m) = resolver.resolve(path, module, &child).filter(|m| m.last() == path.last()) {
                    brought.insert(name, m);
                }
            }
            let scope = |name: &str| child(name).or_else(|| brought.get(name).cloned());
            let in_uses = w.uses.iter().flat_map(|(public, leaves)| leaves.iter().map(move |(p, _)| (*public, p)));
            let mut found = BTreeSet::new();
            for (public, path) in in_uses.chain(w.paths.iter().map(|p| (false, p))) {
                let Some(m) = resolver.resolve(path, module, &scope) else { continue };
                let own_child = m.len() > module.len() && m.starts_with(module);
                if &m != module && !m.is_empty() && !(public && own_child) {
                    found.insert(m);
                }
            }
            imports.insert(module.clone(), found);
        }
        Graph { imports }
    }

    /// The crate under `src`: every source file but the binary's and the test modules, each
    /// read by `code` (which cuts its test module off).
    pub fn of_crate(src: &Path, sources: &[std::path::PathBuf], code: impl Fn(&Path) -> String) -> Graph {
        let files: Vec<(Module, String)> =
            sources.iter().filter_map(|f| Some((module_of(f.strip_prefix(src).ok()?)?, code(f)))).collect();
        Graph::new(&files)
    }

    /// The modules `from` imports, by name.
    pub fn imports_of(&self, from: &str) -> Vec<String> {
        self.imports
            .iter()
            .find(|(m, _)| name(m) == from)
            .into_iter()
            .flat_map(|(_, to)| to.iter().map(|m| name(m)))
            .collect()
    }

    fn reachable(&self, from: &Module, forward: bool) -> BTreeSet<&Module> {
        let mut seen = BTreeSet::new();
        let mut queue = VecDeque::from([from]);
        while let Some(m) = queue.pop_front() {
            let next: Vec<&Module> = if forward {
                self.imports.get(m).into_iter().flatten().collect()
            } else {
                self.imports.iter().filter(|(_, to)| to.contains(m)).map(|(f, _)| f).collect()
            };
            for n in next {
                if seen.insert(n) {
                    queue.push_back(n);
                }
            }
        }
        seen
    }

    /// The tangles: each set of two or more modules that import one another in a circle (a
    /// strongly connected component), by name, sorted.
    pub fn tangles(&self) -> Vec<Vec<String>> {
        let mut tangles: Vec<Vec<String>> = Vec::new();
        for m in self.imports.keys() {
            let (ahead, behind) = (self.reachable(m, true), self.reachable(m, false));
            if !ahead.contains(m) || tangles.iter().any(|t| t.contains(&name(m))) {
                continue;
            }
            let mut tangle: Vec<String> = ahead.intersection(&behind).map(|m| name(m)).collect();
            tangle.sort();
            tangles.push(tangle);
        }
        tangles
    }

    /// The shortest circle of imports from the module named `start` back to it, as the modules
    /// in order (the first again at the end); `None` when it is on none.
    pub fn circle_through(&self, start: &str) -> Option<Vec<String>> {
        let start = self.imports.keys().find(|m| name(m) == start)?;
        let mut came_from: BTreeMap<&Module, &Module> = BTreeMap::new();
        let mut queue = VecDeque::from([start]);
        while let Some(m) = queue.pop_front() {
            for next in self.imports.get(m).into_iter().flatten() {
                if next == start {
                    let mut back = vec![name(m)];
                    let mut at = m;
                    while at != start {
                        at = came_from[at];
                        back.push(name(at));
                    }
                    back.reverse();
                    back.push(name(start));
                    return Some(back);
                }
                if next != start && !came_from.contains_key(next) {
                    came_from.insert(next, m);
                    queue.push_back(next);
                }
            }
        }
        None
    }
}
