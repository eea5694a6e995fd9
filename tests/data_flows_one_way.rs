//! The library's source files ⇒ the graph of which file uses which: data flows one way.
//!
//! A file uses another when its code (comments and unit tests left out) names a path into
//! it (`crate::sim::loads::Loads`, `super::plant::Plant`, `use crate::io::{plot, html}`).
//! A folder's `mod.rs` only lists and re-exports its files, so a path that ends there is
//! not followed. The stages under `src/` keep the order of the README's data flow.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The stages in data-flow order: a file may use its own stage and those before it.
const STAGES: [(&str, usize); 10] = [
    ("io", 0),
    ("shipped", 0),
    ("robot", 1),
    ("scenario", 2),
    ("sim", 3),
    ("output", 4),
    ("workspace", 4),
    ("plan", 5),
    ("sweep", 6),
    ("commands", 7),
];

/// A source file: its module path and its code without comments and unit tests.
struct Source {
    module: Vec<String>,
    code: String,
}

fn sources(dir: &Path, out: &mut BTreeMap<PathBuf, Source>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            let text = text.split("#[cfg(test)]").next().unwrap();
            let code: String = text
                .lines()
                .map(|l| match l.find("//") {
                    Some(k) => &l[..k],
                    None => l,
                })
                .collect::<Vec<_>>()
                .join("\n");
            let relative = path.strip_prefix("src").unwrap().with_extension("");
            let mut module: Vec<String> = relative.iter().map(|c| c.to_string_lossy().into_owned()).collect();
            if matches!(module.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                module.pop();
            }
            out.insert(path, Source { module, code });
        }
    }
}

fn is_folder_index(path: &Path) -> bool {
    matches!(path.file_stem().and_then(|s| s.to_str()), Some("mod" | "lib" | "main"))
}

/// The file a module path lands in: the longest prefix that is a file of its own.
fn resolve<'a>(by_module: &'a BTreeMap<Vec<String>, PathBuf>, path: &[String]) -> Option<&'a PathBuf> {
    (1..=path.len()).rev().find_map(|n| by_module.get(&path[..n]))
}

fn identifier_path(text: &str) -> Vec<String> {
    text.split("::")
        .map(|p| p.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>())
        .take_while(|p| !p.is_empty())
        .collect()
}

/// Every file each file uses (files of its own folder index left out).
fn graph() -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let mut files = BTreeMap::new();
    sources(Path::new("src"), &mut files);
    let by_module: BTreeMap<Vec<String>, PathBuf> = files.iter().map(|(p, s)| (s.module.clone(), p.clone())).collect();
    let mut edges: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for (path, source) in &files {
        if is_folder_index(path) {
            continue;
        }
        let parent = &source.module[..source.module.len() - 1];
        let mut targets = Vec::new();
        for (root, base) in [("crate::", Vec::new()), ("super::", parent.to_vec())] {
            for (at, _) in source.code.match_indices(root) {
                if at > 0 && source.code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':') {
                    continue;
                }
                let rest = &source.code[at + root.len()..];
                let mut full = base.clone();
                full.extend(identifier_path(rest));
                targets.push(full.clone());
                // `use crate::a::{b, c::d}`: each item of the group
                let prefix: String =
                    rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect();
                if let Some(group) = rest[prefix.len()..].strip_prefix('{') {
                    let group = &group[..group.find('}').unwrap_or(group.len())];
                    for item in group.split(',') {
                        let mut each = full.clone();
                        each.extend(identifier_path(item).into_iter().filter(|p| p != "self"));
                        targets.push(each);
                    }
                }
            }
        }
        for target in targets {
            if let Some(file) = resolve(&by_module, &target)
                && file != path
                && !is_folder_index(file)
            {
                edges.entry(path.clone()).or_default().insert(file.clone());
            }
        }
    }
    edges
}

fn stage_of(path: &Path) -> &str {
    let first = path.strip_prefix("src").unwrap().iter().next().unwrap().to_str().unwrap();
    first.strip_suffix(".rs").unwrap_or(first)
}

fn rank(stage: &str) -> Option<usize> {
    STAGES.iter().find(|(s, _)| *s == stage).map(|(_, r)| *r)
}

#[test]
fn no_file_uses_a_file_that_uses_it_back() {
    let edges = graph();
    assert!(edges.len() > 40, "the graph should see the library's files, found {}", edges.len());
    let reaches = |from: &PathBuf, to: &PathBuf| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(f) = stack.pop() {
            if &f == to {
                return true;
            }
            if seen.insert(f.clone()) {
                stack.extend(edges.get(&f).into_iter().flatten().cloned());
            }
        }
        false
    };
    let circles: Vec<String> = edges
        .iter()
        .flat_map(|(a, bs)| bs.iter().map(move |b| (a, b)))
        .filter(|(a, b)| reaches(b, a))
        .map(|(a, b)| format!("{} uses {}, which leads back", a.display(), b.display()))
        .collect();
    assert!(circles.is_empty(), "circles between files:\n{}", circles.join("\n"));
}

#[test]
fn each_stage_uses_only_the_stages_before_it() {
    let edges = graph();
    let mut wrong = Vec::new();
    for (from, tos) in &edges {
        let stage = stage_of(from);
        let mine = rank(stage).unwrap_or_else(|| panic!("{} is in no stage of the list", from.display()));
        for to in tos {
            let theirs = rank(stage_of(to)).unwrap_or_else(|| panic!("{} is in no stage of the list", to.display()));
            if stage != stage_of(to) && theirs >= mine {
                wrong.push(format!("{} ({stage}) uses {} ({})", from.display(), to.display(), stage_of(to)));
            }
        }
    }
    assert!(wrong.is_empty(), "against the data flow:\n{}", wrong.join("\n"));
}

#[test]
fn the_loop_uses_nothing_of_the_output_stage() {
    let edges = graph();
    let used: Vec<_> = edges
        .iter()
        .filter(|(from, _)| stage_of(from) == "sim")
        .flat_map(|(from, tos)| tos.iter().filter(|t| stage_of(t) == "output").map(move |t| (from, t)))
        .collect();
    assert!(used.is_empty(), "sim/ uses the output stage: {used:?}");
    // and the output stage does read the loop's files, so the check above looks at real edges
    assert!(edges.iter().any(|(from, tos)| stage_of(from) == "output" && tos.iter().any(|t| stage_of(t) == "sim")));
}
