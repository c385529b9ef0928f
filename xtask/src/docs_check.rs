//! `docs-check`: the relative links and images of `README.md` and `docs/src/*.md` point
//! at files that exist, and their `#anchor`s at headings of the target.

use crate::machine::workspace_root;
use std::path::{Path, PathBuf};

/// One link that does not resolve.
#[derive(Debug, PartialEq, Eq)]
pub struct Broken {
    /// The file the link is in.
    pub file: PathBuf,
    /// Its line (1-based).
    pub line: usize,
    /// The link's target as written.
    pub target: String,
    /// What is wrong.
    pub why: String,
}

/// Checks every page; true when no link is broken (the broken ones are listed).
pub fn docs_check() -> bool {
    let root = workspace_root();
    let mut pages = vec![root.join("README.md")];
    if let Ok(entries) = std::fs::read_dir(root.join("docs/src")) {
        let mut md: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "md"))
            .collect();
        md.sort();
        pages.extend(md);
    }
    let mut broken = Vec::new();
    for page in &pages {
        match std::fs::read_to_string(page) {
            Ok(text) => broken.extend(check_page(page, &text)),
            Err(e) => {
                eprintln!("error: {}: {e}", page.display());
                return false;
            }
        }
    }
    for b in &broken {
        let file = b.file.strip_prefix(&root).unwrap_or(&b.file);
        eprintln!("{}:{}: {}: {}", file.display(), b.line, b.target, b.why);
    }
    if broken.is_empty() {
        println!("docs-check: {} pages, no broken links", pages.len());
        true
    } else {
        eprintln!("docs-check: {} broken links", broken.len());
        false
    }
}

/// The broken relative links of one page, `text` being the contents of `page`.
pub fn check_page(page: &Path, text: &str) -> Vec<Broken> {
    let dir = page.parent().unwrap_or(Path::new("."));
    let mut broken = Vec::new();
    let mut fenced = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        for target in link_targets(line) {
            if let Some(why) = resolve(dir, page, text, &target) {
                broken.push(Broken {
                    file: page.to_path_buf(),
                    line: n + 1,
                    target,
                    why,
                });
            }
        }
    }
    broken
}

/// Why `target` (written in `page`, contents `text`, folder `dir`) does not resolve.
fn resolve(dir: &Path, page: &Path, text: &str, target: &str) -> Option<String> {
    if target.contains("://") || target.starts_with("mailto:") || target.starts_with('/') {
        return None;
    }
    let (path, anchor) = match target.split_once('#') {
        Some((p, a)) => (p, Some(a)),
        None => (target, None),
    };
    let file = if path.is_empty() {
        page.to_path_buf()
    } else {
        dir.join(path)
    };
    if !path.is_empty() && !file.exists() {
        return Some("no such file".into());
    }
    let anchor = anchor.filter(|a| !a.is_empty())?;
    if file.extension().is_none_or(|e| e != "md") {
        return None;
    }
    let contents = if path.is_empty() {
        text.to_string()
    } else {
        std::fs::read_to_string(&file).unwrap_or_default()
    };
    if slugs(&contents).iter().any(|s| s == anchor) {
        None
    } else {
        Some(format!("no heading #{anchor}"))
    }
}

/// The targets of the inline links and images `[..](target)` of one line (code spans
/// skipped; a title after the target dropped).
fn link_targets(line: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut code = false;
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        match chars[i] {
            '`' => code = !code,
            ']' if !code && chars.get(i + 1) == Some(&'(') => {
                let start = i + 2;
                let mut depth = 1;
                let mut j = start;
                while j < chars.len() {
                    match chars[j] {
                        '(' => depth += 1,
                        ')' => {
                            depth -= 1;
                            if depth == 0 {
                                break;
                            }
                        }
                        _ => {}
                    }
                    j += 1;
                }
                if j < chars.len() {
                    let inner: String = chars[start..j].iter().collect();
                    let target = inner
                        .split_whitespace()
                        .next()
                        .unwrap_or("")
                        .trim_start_matches('<')
                        .trim_end_matches('>');
                    if !target.is_empty() {
                        targets.push(target.to_string());
                    }
                    i = j;
                }
            }
            _ => {}
        }
        i += 1;
    }
    targets
}

/// The anchors of a page's headings, as mdBook and GitHub make them: lower case,
/// spaces to `-`, other punctuation but `-` and `_` dropped; repeats get `-1`, `-2`, ….
fn slugs(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#');
        if !title.starts_with(' ') && !title.is_empty() {
            continue;
        }
        let base: String = title
            .trim()
            .chars()
            .filter_map(|c| {
                if c.is_alphanumeric() || c == '-' || c == '_' {
                    Some(c.to_lowercase().collect::<String>())
                } else if c == ' ' {
                    Some("-".into())
                } else {
                    None
                }
            })
            .collect();
        let repeats = out
            .iter()
            .filter(|s| **s == base || s.strip_prefix(&format!("{base}-")).is_some_and(is_count))
            .count();
        out.push(if repeats == 0 {
            base
        } else {
            format!("{base}-{repeats}")
        });
    }
    out
}

fn is_count(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_of_links_and_images_not_code() {
        let line =
            "See [a](x.md#b), ![f](figures/y.svg \"t\") and `[c](z.md)`, [w](https://e.org).";
        assert_eq!(
            link_targets(line),
            ["x.md#b", "figures/y.svg", "https://e.org"]
        );
    }

    #[test]
    fn slugs_follow_mdbook() {
        let text = "# The Guide\n## Fig. 3: lifetimes\n```\n# not a heading\n```\n## The Guide\n";
        assert_eq!(slugs(text), ["the-guide", "fig-3-lifetimes", "the-guide-1"]);
    }

    #[test]
    fn broken_files_and_anchors_are_reported() {
        let dir = std::env::temp_dir().join(format!("docs-check-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("figures")).unwrap();
        std::fs::write(dir.join("other.md"), "# Other\n## A part\n").unwrap();
        std::fs::write(dir.join("figures/x.svg"), "<svg/>").unwrap();
        let page = dir.join("page.md");
        let text = "# Page\n[ok](other.md#a-part) [ok](#page) ![ok](figures/x.svg)\n\
                    [bad](missing.md) [bad](other.md#nowhere) ![bad](figures/none.png)\n\
                    [ext](https://example.org/missing.md)\n";
        let broken = check_page(&page, text);
        std::fs::remove_dir_all(&dir).unwrap();
        let found: Vec<(usize, &str)> =
            broken.iter().map(|b| (b.line, b.target.as_str())).collect();
        assert_eq!(
            found,
            [
                (3, "missing.md"),
                (3, "other.md#nowhere"),
                (3, "figures/none.png")
            ]
        );
    }
}
