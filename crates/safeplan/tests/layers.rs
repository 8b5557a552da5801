//! The engine's geometry, robot model and kinematics in layers, with no import cycles.
//!
//! Reads every source file of the crate and the paths it names (`use crate::…`,
//! `use super::…`, and paths written inline such as `super::descend::sort_descending(…)`),
//! resolves each to the file that defines it, and checks the order declared in `LAYERS`: a
//! file uses only files of lower layers, or files listed before it in its own layer. A
//! `mod.rs` (and `lib.rs`) is a facade: it only declares and re-exports modules, and no file
//! of the layers imports through it (it names the defining file instead), so that a facade
//! never closes a cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers, lowest first, each a list of files (relative to `src/`, without `.rs`) in
/// the order in which they may use each other.
const LAYERS: &[(&str, &[&str])] = &[
    ("foundations", &["error", "math", "limits"]),
    (
        "geometry::build: shapes, coverings, the sphere hierarchy",
        &[
            "geometry/build/shape",
            "geometry/build/ball",
            "geometry/build/distance_ball_ball",
            "geometry/build/distance_ball_shape",
            "geometry/build/tree_settings",
            "geometry/build/cover",
            "geometry/build/tree_budget",
            "geometry/build/sphere_tree",
        ],
    ),
    (
        "robot: the robot model",
        &[
            "robot/joint",
            "robot/joint_shape",
            "robot/link",
            "robot/options",
            "robot/validate",
            "robot/model",
            "robot/dh",
            "robot/urdf_tree",
            "robot/srdf",
            "robot/urdf",
            "robot/builtin",
        ],
    ),
    ("kinematics and mass properties", &["kinematics", "inertia", "batch"]),
    (
        "geometry::layout: accelerated layouts of the hierarchies",
        &[
            "geometry/layout/leaf_block",
            "geometry/layout/link_capsule",
            "geometry/layout/leaf_lattice",
            "geometry/layout/solid",
            "geometry/layout/tree_layout",
            "geometry/layout/environment",
            "geometry/layout/self_pairs",
            "geometry/layout/robot_geometry",
        ],
    ),
    (
        "geometry::query: the distance queries",
        &[
            "geometry/query/search",
            "geometry/query/descend",
            "geometry/query/descend_blocks",
            "geometry/query/compare_lattice",
            "geometry/query/compare_solid",
            "geometry/query/root_stage",
            "geometry/query/distance",
            "geometry/query/scratch",
            "geometry/query/distance_robot_environment",
            "geometry/query/distance_self",
            "geometry/query/distance_plane",
            "geometry/query/brute_force",
            "geometry/query/distance_batch",
        ],
    ),
];

/// Files that only declare and re-export modules.
const FACADES: &[&str] =
    &["lib", "geometry/mod", "geometry/build/mod", "geometry/layout/mod", "geometry/query/mod", "robot/mod"];

/// Directories (relative to `src/`) every file of which must be in a layer or a facade.
const COVERED: &[&str] = &["geometry", "robot", "kinematics.rs"];

/// Every `.rs` file under `src/`: its name (relative, without `.rs`) and text.
fn sources() -> BTreeMap<String, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    let mut dirs = vec![root.clone()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("src is readable") {
            let path = entry.expect("a directory entry").path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(&root).expect("under src").with_extension("");
                let name = rel.to_string_lossy().replace('\\', "/");
                out.insert(name, std::fs::read_to_string(&path).expect("a source file is readable"));
            }
        }
    }
    out
}

/// The module path of a file: `geometry/build/shape` -> [geometry, build, shape],
/// `geometry/mod` -> [geometry], `lib` -> [].
fn module_of(file: &str) -> Vec<String> {
    if file == "lib" {
        return Vec::new();
    }
    let mut parts: Vec<String> = file.split('/').map(str::to_string).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The code of `src` with comments, strings and character literals blanked (newlines kept),
/// so that only the paths the compiler reads remain.
fn code_only(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            loop {
                if i >= c.len() {
                    break;
                }
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r' && (next == Some('"') || next == Some('#')) && !ident_char(prev(&c, i)) {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            let close: String = std::iter::once('"').chain(std::iter::repeat_n('#', hashes)).collect();
            let rest: String = c[j + 1..].iter().collect();
            let len = rest.find(&close).map_or(rest.chars().count(), |k| rest[..k].chars().count());
            let end = (j + 1 + len + close.len()).min(c.len());
            out.extend(c[i..end].iter().map(|&ch| blank(ch)));
            i = end;
        } else if c[i] == '"' {
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c[i] == '\'' && (next == Some('\\') || c.get(i + 2) == Some(&'\'')) {
            // A character literal ('x', '\n', '\u{..}'), not a lifetime.
            // After a backslash the escaped character comes first ('\'', '\\', '\u{..}').
            let mut j = if next == Some('\\') { i + 3 } else { i + 2 };
            while j < c.len() && c[j] != '\'' {
                j += 1;
            }
            let end = (j + 1).min(c.len());
            out.extend(c[i..end].iter().map(|&ch| blank(ch)));
            i = end;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn prev(c: &[char], i: usize) -> char {
    if i == 0 {
        ' '
    } else {
        c[i - 1]
    }
}

fn ident_char(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The ranges of inline modules (`mod tests { … }`) in `code`, with their names.
fn inline_modules(code: &str) -> Vec<(usize, usize, String)> {
    let bytes = code.as_bytes();
    let mut out = Vec::new();
    let mut search = 0;
    while let Some(k) = code[search..].find("mod ") {
        let at = search + k;
        search = at + 4;
        if at > 0 && ident_char(bytes[at - 1] as char) {
            continue;
        }
        let rest = &code[at + 4..];
        let name: String = rest.trim_start().chars().take_while(|&ch| ident_char(ch)).collect();
        let after = rest.trim_start()[name.len()..].trim_start();
        if name.is_empty() || !after.starts_with('{') {
            continue;
        }
        let open = code.len() - after.len();
        let mut depth = 0;
        let mut close = code.len();
        for (j, ch) in code[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        close = open + j;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.push((open, close, name));
    }
    out
}

/// Every path that starts with `crate`, `super` or `self` in `code`, as (byte offset, path
/// segments), with use-tree groups (`a::{b, c::d}`) expanded into one path each.
fn paths(code: &str) -> Vec<(usize, Vec<String>)> {
    let chars: Vec<(usize, char)> = code.char_indices().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let (at, ch) = chars[i];
        let starts = ["crate::", "super::", "self::"].iter().any(|p| code[at..].starts_with(p));
        if starts && (i == 0 || !ident_char(chars[i - 1].1) && chars[i - 1].1 != ':') && ch.is_alphabetic() {
            let (tree, used) = use_tree(&code[at..]);
            for p in tree {
                out.push((at, p));
            }
            i += code[at..at + used].chars().count().max(1);
        } else {
            i += 1;
        }
    }
    out
}

/// The paths of the use tree (or plain path) at the start of `s`, and the bytes it spans.
fn use_tree(s: &str) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    let mut k = 0;
    loop {
        let rest = &s[k..];
        let trimmed = rest.trim_start();
        k += rest.len() - trimmed.len();
        if trimmed.starts_with('{') {
            let (groups, used) = group(&s[k + 1..]);
            let paths = groups
                .into_iter()
                .map(|g| prefix.iter().cloned().chain(g.into_iter().filter(|x| x != "self")).collect())
                .collect();
            return (paths, k + 1 + used);
        }
        let ident: String = trimmed.chars().take_while(|&ch| ident_char(ch)).collect();
        if ident.is_empty() {
            return (vec![prefix], k);
        }
        prefix.push(ident.clone());
        k += ident.len();
        if s[k..].starts_with("::") {
            k += 2;
        } else {
            return (vec![prefix], k);
        }
    }
}

/// The items of a use-tree group after its `{`, and the bytes up to its `}` included.
fn group(s: &str) -> (Vec<Vec<String>>, usize) {
    let mut out = Vec::new();
    let mut k = 0;
    loop {
        let rest = &s[k..];
        let trimmed = rest.trim_start();
        k += rest.len() - trimmed.len();
        if trimmed.is_empty() {
            return (out, k);
        }
        if trimmed.starts_with('}') {
            return (out, k + 1);
        }
        if trimmed.starts_with(',') || trimmed.starts_with('*') {
            k += 1;
            continue;
        }
        if trimmed.starts_with("as ") {
            k += 3;
            let alias = s[k..].trim_start();
            k += s[k..].len() - alias.len();
            k += alias.chars().take_while(|&ch| ident_char(ch)).count();
            continue;
        }
        let (paths, used) = use_tree(trimmed);
        out.extend(paths);
        k += used.max(1);
    }
}

/// The module `path` names, from the module `base` it is written in: `crate`, `self` and
/// each `super` resolved.
fn absolute(base: &[String], path: &[String]) -> Vec<String> {
    let mut module: Vec<String> = base.to_vec();
    let mut rest = path;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            module.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        _ => {}
    }
    while rest.first().is_some_and(|s| s == "super") {
        module.pop();
        rest = &rest[1..];
    }
    module.extend(rest.iter().cloned());
    module
}

/// The file that defines the longest module prefix of `path`.
fn defining_file<'a>(modules: &'a BTreeMap<Vec<String>, String>, path: &[String]) -> &'a str {
    (0..=path.len()).rev().find_map(|n| modules.get(&path[..n])).map_or("lib", String::as_str)
}

/// Every file's uses: the other files its paths resolve to.
fn uses(sources: &BTreeMap<String, String>) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeMap<Vec<String>, String> = sources.keys().map(|f| (module_of(f), f.clone())).collect();
    let mut out = BTreeMap::new();
    for (file, src) in sources {
        let code = code_only(src);
        let inline = inline_modules(&code);
        let own = module_of(file);
        let mut targets = BTreeSet::new();
        for (at, path) in paths(&code) {
            let mut base = own.clone();
            for (open, close, name) in &inline {
                if *open < at && at < *close {
                    base.push(name.clone());
                }
            }
            let target = defining_file(&modules, &absolute(&base, &path));
            if target != file {
                targets.insert(target.to_string());
            }
        }
        out.insert(file.clone(), targets);
    }
    out
}

/// Each layered file's (layer, position in the order).
fn ranks() -> BTreeMap<&'static str, (usize, usize)> {
    let mut out = BTreeMap::new();
    let mut position = 0;
    for (layer, (_, files)) in LAYERS.iter().enumerate() {
        for f in *files {
            assert!(out.insert(*f, (layer, position)).is_none(), "{f} is listed twice in LAYERS");
            position += 1;
        }
    }
    out
}

/// Every use of a layered file that breaks the order: upward, sideways to a later file of its
/// layer, through a facade, or to a file in no layer.
fn violations(sources: &BTreeMap<String, String>) -> Vec<String> {
    let ranks = ranks();
    let mut out = Vec::new();
    for (file, targets) in uses(sources) {
        let Some(&(layer, position)) = ranks.get(file.as_str()) else { continue };
        for t in targets {
            if FACADES.contains(&t.as_str()) {
                out.push(format!("{file} imports through the facade {t}.rs: name the defining file"));
            } else if let Some(&(target_layer, target_position)) = ranks.get(t.as_str()) {
                if target_position >= position {
                    out.push(format!(
                        "{file} (layer '{}') uses {t} (layer '{}'), which is not before it",
                        LAYERS[layer].0, LAYERS[target_layer].0
                    ));
                }
            } else {
                out.push(format!("{file} (layer '{}') uses {t}, which is in no layer", LAYERS[layer].0));
            }
        }
    }
    out
}

/// A cycle of uses among the files not in `FACADES`, as the files around it; None when there
/// is none.
fn cycle(uses: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        f: &str,
        uses: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(f.to_string(), 1);
        stack.push(f.to_string());
        for t in uses.get(f).into_iter().flatten().filter(|t| !FACADES.contains(&t.as_str())) {
            match state.get(t.as_str()) {
                Some(1) => {
                    let start = stack.iter().position(|s| s == t).unwrap_or(0);
                    let mut found = stack[start..].to_vec();
                    found.push(t.clone());
                    return Some(found);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(t, uses, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(f.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for f in uses.keys().filter(|f| !FACADES.contains(&f.as_str())) {
        if !state.contains_key(f.as_str()) {
            if let Some(c) = visit(f, uses, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// The uses restricted to the layered files.
fn layered_uses(sources: &BTreeMap<String, String>) -> BTreeMap<String, BTreeSet<String>> {
    let ranks = ranks();
    uses(sources).into_iter().filter(|(f, _)| ranks.contains_key(f.as_str())).collect()
}

#[test]
fn every_geometry_robot_and_kinematics_file_is_in_a_layer_or_a_facade() {
    let ranks = ranks();
    let sources = sources();
    let missing: Vec<&String> = sources
        .keys()
        .filter(|f| COVERED.iter().any(|d| f.starts_with(d.trim_end_matches(".rs"))))
        .filter(|f| !ranks.contains_key(f.as_str()) && !FACADES.contains(&f.as_str()))
        .collect();
    assert!(missing.is_empty(), "files in no layer (add them to LAYERS): {missing:?}");
    let gone: Vec<&&str> = ranks.keys().chain(FACADES).filter(|f| !sources.contains_key(**f)).collect();
    assert!(gone.is_empty(), "LAYERS or FACADES name files that do not exist: {gone:?}");
}

#[test]
fn every_layered_file_uses_only_files_below_it() {
    let v = violations(&sources());
    assert!(v.is_empty(), "{} uses break the layers:\n{}", v.len(), v.join("\n"));
}

#[test]
fn the_layered_files_use_each_other_without_a_cycle() {
    let found = cycle(&layered_uses(&sources()));
    assert!(found.is_none(), "import cycle: {}", found.unwrap_or_default().join(" -> "));
}

#[test]
fn facades_only_declare_and_re_export_modules() {
    let sources = sources();
    for f in FACADES {
        let code = code_only(&sources[*f]);
        let mut rest = code.as_str();
        // Statements and attributes, up to each `;` or `]`.
        while let Some(end) = rest.find([';', ']']) {
            let statement = rest[..=end].trim();
            let allowed = ["mod ", "pub mod ", "pub(crate) mod ", "pub use ", "pub(crate) use ", "#", "#!"]
                .iter()
                .any(|p| statement.starts_with(p));
            assert!(allowed, "{f}.rs holds more than declarations and re-exports: `{statement}`");
            rest = &rest[end + 1..];
        }
        assert!(rest.trim().is_empty(), "{f}.rs ends in code: `{}`", rest.trim());
    }
}

#[test]
fn the_checker_catches_a_planted_upward_import_and_a_planted_cycle() {
    let clean = sources();
    let mut planted = clean.clone();
    let tree = planted.get_mut("geometry/build/sphere_tree").expect("sphere_tree.rs exists");
    tree.push_str("\nfn planted() { let _ = crate::geometry::query::search::Search::new(); }\n");
    let v = violations(&planted);
    assert!(
        v.iter().any(|m| m.contains("geometry/build/sphere_tree") && m.contains("query/search")),
        "{v:?}"
    );

    let mut planted = clean.clone();
    let ball = planted.get_mut("geometry/build/ball").expect("ball.rs exists");
    ball.push_str("\n#[cfg(test)]\nmod tests {\n    use super::super::cover::Piece;\n}\n");
    let found = cycle(&layered_uses(&planted)).expect("ball -> cover -> ball is a cycle");
    assert!(found.contains(&"geometry/build/ball".to_string()), "{found:?}");

    let mut planted = clean;
    let dh = planted.get_mut("robot/dh").expect("robot/dh.rs exists");
    dh.push_str("\nuse crate::geometry::Shape as Planted;\n");
    let v = violations(&planted);
    assert!(v.iter().any(|m| m.contains("robot/dh imports through the facade geometry/mod.rs")), "{v:?}");
}

#[test]
fn comments_strings_and_lifetimes_name_no_paths() {
    let code = code_only(
        "// use crate::a;\n/* crate::b */ let s = \"crate::c\"; let r = r#\"super::d\"#;\nfn f<'a>(x: &'a u8) -> [char; 3] { ['x', '\\'', '\\\\'] }\nuse crate::e::{f, g::h};",
    );
    let found: Vec<Vec<String>> = paths(&code).into_iter().map(|(_, p)| p).collect();
    let want: Vec<Vec<String>> = [vec!["crate", "e", "f"], vec!["crate", "e", "g", "h"]]
        .iter()
        .map(|p| p.iter().map(|s| s.to_string()).collect())
        .collect();
    assert_eq!(found, want);
}
