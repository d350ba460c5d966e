//! The Markdown files link only to what exists: every relative link `[text](path)` or
//! `[text](path#anchor)` of every Markdown file in the workspace resolves to a file or folder, and
//! every anchor into a Markdown file names one of its headings by GitHub's slug rule. And the
//! README stays a short entry point: at most 250 lines, the rest in `docs/` and crate READMEs.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use tests::workspace_root;

/// The README's limit: an entry point a newcomer reads to the end.
const README_MAX_LINES: usize = 250;

/// Every Markdown file of the workspace, relative to its root: the tracked ones and the untracked
/// ones git does not ignore (new files count before they are committed), or, without git, every
/// `*.md` under the root.
fn markdown_files(root: &Path) -> Vec<PathBuf> {
    let git = |args: &[&str]| -> Option<Vec<String>> {
        let out = Command::new("git").current_dir(root).args(args).output().ok()?;
        out.status.success().then(|| String::from_utf8_lossy(&out.stdout).lines().map(str::to_owned).collect())
    };
    let listed = git(&["ls-files", "*.md"])
        .zip(git(&["ls-files", "--others", "--exclude-standard", "*.md"]))
        .map(|(tracked, untracked)| tracked.into_iter().chain(untracked).map(PathBuf::from).collect::<Vec<_>>());
    let files = listed.unwrap_or_else(|| {
        let mut found = Vec::new();
        walk(root, root, &mut found);
        found
    });
    let skipped =
        |p: &Path| p.components().any(|c| matches!(c.as_os_str().to_str(), Some("target" | ".pytest_cache" | ".git")));
    let unique: BTreeSet<PathBuf> = files.into_iter().filter(|p| !skipped(p) && root.join(p).is_file()).collect();
    unique.into_iter().collect()
}

/// Collects `*.md` files under `dir` into `found`, relative to `root`.
fn walk(root: &Path, dir: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            walk(root, &path, found);
        } else if path.extension().is_some_and(|e| e == "md") {
            found.push(path.strip_prefix(root).expect("under the root").to_path_buf());
        }
    }
}

/// `text` with fenced code blocks blanked line for line, so that offsets keep their line numbers.
fn without_fences(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut fence: Option<(char, usize)> = None;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        let marker = trimmed.chars().next().filter(|c| *c == '`' || *c == '~');
        let run = marker.map_or(0, |m| trimmed.chars().take_while(|c| *c == m).count());
        match (fence, marker) {
            (None, Some(m)) if run >= 3 => fence = Some((m, run)),
            (Some((m, open)), Some(c)) if c == m && run >= open && trimmed[run..].trim().is_empty() => fence = None,
            (None, _) => {
                out.push_str(line);
                continue;
            }
            _ => {}
        }
        out.push_str(if line.ends_with('\n') { "\n" } else { "" });
    }
    out
}

/// `text` with every inline code span replaced by spaces (newlines kept). A span is a run of n
/// backticks closed by the next run of exactly n within the same paragraph; an unclosed run is
/// literal text.
fn without_code_spans(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = bytes.to_vec();
    let run_at = |i: usize| bytes[i..].iter().take_while(|b| **b == b'`').count();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'`' || (i > 0 && bytes[i - 1] == b'\\') {
            i += 1;
            continue;
        }
        let n = run_at(i);
        let mut j = i + n;
        let mut close = None;
        while j < bytes.len() {
            if bytes[j..].starts_with(b"\n\n") {
                break;
            }
            if bytes[j] == b'`' {
                let m = run_at(j);
                if m == n {
                    close = Some(j + m);
                    break;
                }
                j += m;
            } else {
                j += 1;
            }
        }
        match close {
            Some(end) => {
                for b in &mut out[i..end] {
                    if *b != b'\n' {
                        *b = b' ';
                    }
                }
                i = end;
            }
            None => i += n,
        }
    }
    // Every byte of a span became a space, so no character was cut: the text stays UTF-8.
    String::from_utf8(out).expect("UTF-8")
}

/// Every link destination in `text` (already without code) with its 1-based line: inline links
/// and images `[text](destination "title")`, and reference definitions `[label]: destination`.
fn link_targets(text: &str) -> Vec<(usize, String)> {
    let bytes = text.as_bytes();
    let line_of = |offset: usize| text[..offset].matches('\n').count() + 1;
    let mut links = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'[' || (i > 0 && bytes[i - 1] == b'\\') {
            i += 1;
            continue;
        }
        // The matching `]`, nested brackets allowed, not across a blank line.
        let mut depth = 0usize;
        let mut j = i;
        let mut close = None;
        while j < bytes.len() {
            match bytes[j] {
                b'\\' => j += 1,
                b'[' => depth += 1,
                b']' => {
                    depth -= 1;
                    if depth == 0 {
                        close = Some(j);
                        break;
                    }
                }
                b'\n' if bytes.get(j + 1) == Some(&b'\n') => break,
                _ => {}
            }
            j += 1;
        }
        let Some(close) = close else {
            i += 1;
            continue;
        };
        if bytes.get(close + 1) == Some(&b'(') {
            if let Some((destination, end)) = inline_destination(text, close + 2) {
                links.push((line_of(close + 1), destination));
                i = end;
                continue;
            }
        } else if bytes.get(close + 1) == Some(&b':') && bytes.get(i + 1) != Some(&b'^') && starts_line(text, i) {
            // A reference definition; `[^1]:` is a footnote, not a link.
            let rest = text[close + 2..].lines().next().unwrap_or("").trim();
            if let Some(destination) = rest.split_whitespace().next() {
                links.push((line_of(close), destination.trim_start_matches('<').trim_end_matches('>').to_owned()));
            }
        }
        i += 1;
    }
    links
}

/// Whether only up to three spaces stand between the line's start and `offset`.
fn starts_line(text: &str, offset: usize) -> bool {
    let start = text[..offset].rfind('\n').map_or(0, |n| n + 1);
    let indent = &text[start..offset];
    indent.len() <= 3 && indent.bytes().all(|b| b == b' ')
}

/// The destination of an inline link whose `(` ends just before `start`, and the offset after its
/// `)`: `<…>` or a run without spaces and with balanced parentheses, then an optional title.
fn inline_destination(text: &str, start: usize) -> Option<(String, usize)> {
    let rest = &text[start..];
    let body = rest.trim_start_matches([' ', '\n']);
    let skipped = rest.len() - body.len();
    let (destination, used) = if let Some(angled) = body.strip_prefix('<') {
        let end = angled.find('>')?;
        (angled[..end].to_owned(), end + 2)
    } else {
        let mut depth = 0i32;
        let mut end = body.len();
        for (k, c) in body.char_indices() {
            match c {
                '(' => depth += 1,
                ')' if depth == 0 => {
                    end = k;
                    break;
                }
                ')' => depth -= 1,
                c if c.is_whitespace() => {
                    end = k;
                    break;
                }
                _ => {}
            }
        }
        (body[..end].to_owned(), end)
    };
    let close = body[used..].find(')')?;
    Some((destination, start + skipped + used + close + 1))
}

/// GitHub's anchor for a heading: its text lowercased, spaces to `-`, every other character but
/// letters, digits, `-` and `_` dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

/// A heading's text as GitHub renders it for its anchor: links reduced to their text, the ATX
/// closing hashes gone.
fn heading_text(raw: &str) -> String {
    let raw = raw.trim().trim_end_matches('#').trim_end();
    let mut text = String::new();
    let mut rest = raw;
    while let Some(open) = rest.find('[') {
        let Some(mid) = rest[open..].find("](") else { break };
        let Some(end) = rest[open + mid..].find(')') else { break };
        text.push_str(&rest[..open]);
        text.push_str(&rest[open + 1..open + mid]);
        rest = &rest[open + mid + end + 1..];
    }
    text.push_str(rest);
    text
}

/// The anchors of a Markdown file's headings (ATX and setext), with GitHub's `-1`, `-2`, … for
/// repeated ones.
fn anchors(markdown: &str) -> BTreeSet<String> {
    let text = without_fences(markdown);
    let lines: Vec<&str> = text.lines().collect();
    let mut seen = BTreeSet::new();
    let mut add = |heading: &str| {
        let base = slug(&heading_text(heading));
        let mut anchor = base.clone();
        let mut n = 0;
        while !seen.insert(anchor.clone()) {
            n += 1;
            anchor = format!("{base}-{n}");
        }
    };
    for (k, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let hashes = trimmed.chars().take_while(|c| *c == '#').count();
        if (1..=6).contains(&hashes) && line.len() - trimmed.len() <= 3 {
            let after = &trimmed[hashes..];
            if after.is_empty() || after.starts_with(' ') || after.starts_with('\t') {
                add(after);
                continue;
            }
        }
        let underline = line.trim();
        let setext =
            !underline.is_empty() && (underline.bytes().all(|b| b == b'=') || underline.bytes().all(|b| b == b'-'));
        if setext && k > 0 {
            let previous = lines[k - 1].trim();
            let paragraph = !previous.is_empty()
                && !previous.starts_with(['#', '|', '-', '*', '>'])
                && !previous.chars().next().is_some_and(|c| c.is_ascii_digit());
            if paragraph {
                add(previous);
            }
        }
    }
    seen
}

/// `%XX` escapes of a link destination decoded.
fn percent_decoded(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        let escape = (bytes[i] == b'%' && i + 2 < bytes.len()).then(|| (hex(bytes[i + 1]), hex(bytes[i + 2])));
        if let Some((Some(high), Some(low))) = escape {
            out.push((high * 16 + low) as u8);
            i += 3;
            continue;
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Whether a destination names a scheme (`https:`, `mailto:`, …) rather than a relative path.
fn has_scheme(destination: &str) -> bool {
    match destination.split_once(':') {
        Some((scheme, _)) => {
            !scheme.is_empty()
                && scheme.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && scheme.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        }
        None => false,
    }
}

/// The broken links of one Markdown file (`file` relative to `root`), as `file:line: target`.
fn broken_links(root: &Path, file: &Path) -> Vec<String> {
    let markdown = std::fs::read_to_string(root.join(file)).unwrap_or_else(|e| panic!("read {}: {e}", file.display()));
    let text = without_code_spans(&without_fences(&markdown));
    let dir = file.parent().unwrap_or(Path::new(""));
    let mut broken = Vec::new();
    for (line, destination) in link_targets(&text) {
        if destination.is_empty() || has_scheme(&destination) || destination.starts_with("//") {
            continue;
        }
        let (path, anchor) = match destination.split_once('#') {
            Some((path, anchor)) => (path, Some(anchor)),
            None => (destination.as_str(), None),
        };
        let path = percent_decoded(path.split('?').next().unwrap_or(""));
        let target = if path.is_empty() {
            root.join(file)
        } else if let Some(from_root) = path.strip_prefix('/') {
            root.join(from_root)
        } else {
            root.join(dir).join(&path)
        };
        let ok = target.exists()
            && match anchor {
                Some(anchor) if target.is_file() && target.extension().is_some_and(|e| e == "md") => {
                    let headings = anchors(&std::fs::read_to_string(&target).unwrap_or_default());
                    headings.contains(&percent_decoded(anchor))
                }
                _ => true,
            };
        if !ok {
            broken.push(format!("{}:{line}: {destination}", file.display()));
        }
    }
    broken
}

#[test]
fn every_relative_markdown_link_resolves() {
    let root = workspace_root();
    let files = markdown_files(&root);
    assert!(files.iter().any(|f| f == Path::new("README.md")), "the Markdown files include README.md: {files:?}");
    let broken: Vec<String> = files.iter().flat_map(|file| broken_links(&root, file)).collect();
    assert!(broken.is_empty(), "{} broken Markdown link(s):\n{}", broken.len(), broken.join("\n"));
}

#[test]
fn the_readme_is_at_most_250_lines() {
    let readme = std::fs::read_to_string(workspace_root().join("README.md")).expect("README.md");
    let lines = readme.lines().count();
    assert!(
        lines <= README_MAX_LINES,
        "README.md has {lines} lines, more than {README_MAX_LINES}: move the detail into docs/ or a crate's README"
    );
}

#[test]
fn the_link_checker_reads_markdown_as_github_does() {
    assert_eq!(
        slug(&heading_text("Pictures of latency: `latency.png` and `compare`")),
        "pictures-of-latency-latencypng-and-compare"
    );
    assert_eq!(slug(&heading_text("The model: `models/space_arm.urdf`")), "the-model-modelsspace_armurdf");
    assert_eq!(slug(&heading_text("Two hosts (2026-12-16) ##")), "two-hosts-2026-12-16");
    assert_eq!(slug(&heading_text("See [the docs](docs/x.md) here")), "see-the-docs-here");
    let text = "# A\n## A\nB\n---\n```\n# not a heading\n```\n";
    assert_eq!(anchors(text), ["a", "a-1", "b"].map(String::from).into());
    let code = without_code_spans(&without_fences(
        "a [x](one.md) `[y](two.md)` ``[`z`](three.md)``\n```\n[w](four.md)\n```\n[`v`](five.md#h)\n",
    ));
    let targets: Vec<String> = link_targets(&code).into_iter().map(|(_, t)| t).collect();
    assert_eq!(targets, ["one.md", "five.md#h"]);
    let wrapped = link_targets("see ([Wait\nstrategies](#wait-strategies \"title\")) and [r]: ref.md\n[d]: <def.md>\n");
    assert_eq!(wrapped, [(2, "#wait-strategies".to_owned()), (3, "def.md".to_owned())]);
    assert_eq!(percent_decoded("a%20b%2"), "a b%2");
    assert!(has_scheme("https://example.org") && has_scheme("mailto:a@b") && !has_scheme("docs/a.md#b:c"));
}
