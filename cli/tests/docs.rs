//! The documentation's promises: every `$ thermofrac …` line of a ```` ```console ````
//! block in README.md and the guide (docs/src/*.md) runs with this binary and does what
//! it shows, every ```` ```sh ```` block that begins with `out=$(mktemp -d)` (the
//! convention for an example that writes files) runs as a script from the repository's
//! root, and every Markdown table row has as many cells as its header.

use std::path::{Path, PathBuf};
use std::process::Command;

/// README.md and every page of the guide, in a fixed order.
fn documents() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root.join("docs/src"))
        .expect("docs/src exists")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    pages.sort();
    let mut all = vec![root.join("README.md")];
    all.extend(pages);
    all
}

/// Every document's text, read, for `f` to go through its lines.
fn each_document(mut f: impl FnMut(&Path, &[Line<'_>])) {
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("a readable document");
        f(&doc, &lines(&text));
    }
}

/// A line of a document, with its number (from 1) and whether it lies in a fenced code
/// block (and then the block's info string).
struct Line<'a> {
    number: usize,
    text: &'a str,
    block: Option<&'a str>,
}

/// The lines of `text`, each marked with the fenced code block it lies in. Fences are
/// runs of three or more backticks or tildes, indented or not; a block closes at a line
/// holding only a fence of the same character at least as long.
fn lines(text: &str) -> Vec<Line<'_>> {
    let mut out = Vec::new();
    let mut open: Option<(char, usize, &str)> = None;
    for (i, raw) in text.lines().enumerate() {
        let t = raw.trim();
        let fence = t.chars().next().filter(|c| *c == '`' || *c == '~');
        let run = fence.map_or(0, |c| t.chars().take_while(|x| *x == c).count());
        match open {
            None if run >= 3 => {
                let info = t[run..].trim();
                open = Some((fence.unwrap(), run, info));
            }
            Some((c, n, _)) if fence == Some(c) && run >= n && t.chars().all(|x| x == c) => {
                open = None;
            }
            Some((_, _, info)) => out.push(Line {
                number: i + 1,
                text: raw,
                block: Some(info),
            }),
            None => out.push(Line {
                number: i + 1,
                text: raw,
                block: None,
            }),
        }
    }
    out
}

/// Splits a command line as a POSIX shell does for simple words: whitespace separates
/// words, single quotes keep everything literally, double quotes keep everything but
/// `\"` and `\\`, a backslash outside quotes escapes the next character, and an
/// unquoted `#` at the start of a word begins a comment. Returns the words and the
/// comment (trimmed), or an error for an unterminated quote.
fn split(line: &str) -> Result<(Vec<String>, Option<String>), String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            ' ' | '\t' => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            '#' if !in_word => {
                let comment: String = chars.by_ref().collect();
                return Ok((words, Some(comment.trim().to_string())));
            }
            '\'' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('\'') => break,
                        Some(x) => word.push(x),
                        None => return Err(format!("unterminated ' in {line:?}")),
                    }
                }
            }
            '"' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some('\\') if matches!(chars.peek(), Some('"' | '\\')) => {
                            word.push(chars.next().unwrap());
                        }
                        Some(x) => word.push(x),
                        None => return Err(format!("unterminated \" in {line:?}")),
                    }
                }
            }
            '\\' => {
                in_word = true;
                if let Some(x) = chars.next() {
                    word.push(x);
                }
            }
            _ => {
                in_word = true;
                word.push(c);
            }
        }
    }
    if in_word {
        words.push(word);
    }
    Ok((words, None))
}

#[test]
fn the_splitter_follows_shell_quoting() {
    let (w, c) = split(r#"thermofrac fit "a b.csv" --x 'c "d"' e\ f  # exit 2"#).unwrap();
    assert_eq!(w, ["thermofrac", "fit", "a b.csv", "--x", "c \"d\"", "e f"]);
    assert_eq!(c.as_deref(), Some("exit 2"));
    let (w, c) = split(r#"a "x\"y" b#c"#).unwrap();
    assert_eq!(w, ["a", "x\"y", "b#c"]);
    assert_eq!(c, None);
    assert!(split("a 'b").is_err());
}

/// A scratch directory, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(n: usize) -> Scratch {
        let dir = std::env::temp_dir().join(format!("thermofrac-docs-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a scratch directory");
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn every_console_example_runs() {
    let mut ran = 0;
    each_document(|doc, all| {
        let mut i = 0;
        while i < all.len() {
            let line = &all[i];
            i += 1;
            if line.block != Some("console") {
                continue;
            }
            let Some(rest) = line.text.trim().strip_prefix("$ ") else {
                continue;
            };
            if !rest.starts_with("thermofrac ") {
                continue;
            }
            // A trailing backslash continues the command on the next line.
            let mut command = rest.to_string();
            while command.ends_with('\\') && i < all.len() {
                command.pop();
                command.push(' ');
                command.push_str(all[i].text.trim());
                i += 1;
            }
            let place = format!("{}:{}", doc.display(), line.number);
            let (words, comment) = split(&command).unwrap_or_else(|e| panic!("{place}: {e}"));
            let expect_2 = comment.as_deref() == Some("exit 2");
            let scratch = Scratch::new(ran);
            let out = Command::new(env!("CARGO_BIN_EXE_thermofrac"))
                .args(&words[1..])
                .current_dir(&scratch.0)
                .output()
                .unwrap_or_else(|e| panic!("{place}: cannot run: {e}"));
            let stderr = String::from_utf8_lossy(&out.stderr);
            if expect_2 {
                assert_eq!(out.status.code(), Some(2), "{place}: `{command}`: {stderr}");
            } else {
                assert!(
                    out.status.success(),
                    "{place}: `{command}` failed: {stderr}"
                );
                assert!(
                    !out.stdout.is_empty(),
                    "{place}: `{command}` printed nothing"
                );
            }
            ran += 1;
        }
    });
    assert!(ran >= 10, "only {ran} console examples found");
}

/// The first line of a shell example that writes its files into a scratch directory.
const SCRATCH_LINE: &str = "out=$(mktemp -d)";

#[test]
fn every_scratch_directory_script_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let bin = Path::new(env!("CARGO_BIN_EXE_thermofrac"))
        .parent()
        .expect("the binary's directory")
        .to_path_buf();
    let path = std::env::join_paths(std::iter::once(bin).chain(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    )))
    .expect("a PATH");
    let mut ran = 0;
    each_document(|doc, all| {
        let mut i = 0;
        while i < all.len() {
            let first = &all[i];
            i += 1;
            if first.block != Some("sh") || first.text.trim() != SCRATCH_LINE {
                continue;
            }
            // The block runs to the last line of the same fenced block.
            let mut script = String::from(first.text);
            script.push('\n');
            while i < all.len()
                && all[i].block == Some("sh")
                && all[i].number == all[i - 1].number + 1
            {
                script.push_str(all[i].text);
                script.push('\n');
                i += 1;
            }
            let place = format!("{}:{}", doc.display(), first.number);
            // The scratch directory is removed afterwards, and never the repository.
            script.push_str("case \"$out\" in /tmp/*) rm -rf \"$out\" ;; esac\n");
            let out = Command::new("sh")
                .args(["-eu", "-c", &script])
                .current_dir(&root)
                .env("PATH", &path)
                .output()
                .unwrap_or_else(|e| panic!("{place}: cannot run sh: {e}"));
            assert!(
                out.status.success(),
                "{place}: the script failed: {}\n{script}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(
                !out.stdout.is_empty(),
                "{place}: the script printed nothing"
            );
            ran += 1;
        }
    });
    // The README's campaign and the fitting guide's walk-through at least.
    assert!(ran >= 2, "only {ran} scratch-directory scripts found");
}

/// The number of unescaped `|` in a table row.
fn pipes(row: &str) -> usize {
    let mut n = 0;
    let mut escaped = false;
    for c in row.chars() {
        match c {
            '\\' if !escaped => escaped = true,
            '|' if !escaped => n += 1,
            _ => escaped = false,
        }
        if c != '\\' {
            escaped = false;
        }
    }
    n
}

/// Whether `row` is a table's delimiter row (`|---|:--:|`).
fn delimiter(row: &str) -> bool {
    let t = row.trim();
    t.starts_with('|') && t.contains('-') && t.chars().all(|c| matches!(c, '|' | '-' | ':' | ' '))
}

#[test]
fn every_table_row_has_its_headers_cells() {
    let mut tables = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("a readable document");
        let all: Vec<Line> = lines(&text)
            .into_iter()
            .filter(|l| l.block.is_none())
            .collect();
        let mut i = 0;
        while i + 1 < all.len() {
            let header = all[i].text.trim();
            let consecutive = all[i + 1].number == all[i].number + 1;
            if !(header.starts_with('|') && consecutive && delimiter(all[i + 1].text)) {
                i += 1;
                continue;
            }
            tables += 1;
            let cells = pipes(header);
            let mut j = i + 1;
            while j < all.len()
                && all[j].number == all[i].number + (j - i)
                && all[j].text.trim().starts_with('|')
            {
                assert_eq!(
                    pipes(all[j].text),
                    cells,
                    "{}:{}: a row with another number of cells than its header (line {}): {}",
                    doc.display(),
                    all[j].number,
                    all[i].number,
                    all[j].text
                );
                j += 1;
            }
            i = j;
        }
    }
    assert!(tables >= 5, "only {tables} tables found");
}

/// Whether `text` holds `name` as a whole word (not inside a longer identifier).
fn names(text: &str, name: &str) -> bool {
    let word = |c: char| c.is_alphanumeric() || c == '_';
    text.match_indices(name).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + name.len()..].chars().next();
        !before.is_some_and(word) && !after.is_some_and(word)
    })
}

/// The output schema is declared once (`record!`); the guide names every field it
/// declares: each sample field on the command line's page, each stored column on the
/// sweeps' page.
#[test]
fn every_output_field_is_documented() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/src");
    let page = |name: &str| std::fs::read_to_string(root.join(name)).expect("a guide page");
    let (cli, sweeps) = (page("cli.md"), page("sweeps.md"));
    for field in thermofrac_sweep::sample::SampleRecord::FIELDS {
        assert!(
            names(&cli, field.name),
            "docs/src/cli.md does not name `{}`",
            field.name
        );
    }
    for column in thermofrac_sweep::store::sample_columns() {
        assert!(
            names(&sweeps, column.name),
            "docs/src/sweeps.md does not name the stored column `{}`",
            column.name
        );
    }
    assert!(!names("first_break_force_x", "first_break_force"));
}
