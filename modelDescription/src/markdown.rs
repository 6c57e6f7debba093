//! The Markdown subset the models' READMEs are written in, as HTML: ATX
//! headings, paragraphs, `-` and `1.` lists (with indented continuation
//! lines and blocks), pipe tables, indented code blocks, and the inline
//! forms `code`, **bold** and *italic*. Everything else is text, escaped.

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn indent(line: &str) -> usize {
    line.len() - line.trim_start_matches(' ').len()
}

/// `Some((marker width, ordered))` when the line starts a list item.
fn list_marker(line: &str) -> Option<(usize, bool)> {
    if line.starts_with("- ") {
        return Some((2, false));
    }
    let digits = line.bytes().take_while(u8::is_ascii_digit).count();
    if digits > 0 && line[digits..].starts_with(". ") {
        return Some((digits + 2, true));
    }
    None
}

fn is_table_row(line: &str) -> bool {
    line.starts_with('|')
}

/// A table starts with a row followed by its `|---|---|` separator line (a
/// line that merely starts with `|`, like `|u| ≤ u_max`, is text).
fn table_starts(lines: &[&str], i: usize) -> bool {
    is_table_row(lines[i])
        && lines.get(i + 1).is_some_and(|l| {
            l.starts_with('|')
                && l.contains('-')
                && l.chars().all(|c| matches!(c, '|' | '-' | ':' | ' '))
        })
}

/// Splits a table row into cells; a `|` inside a code span or escaped as
/// `\|` is text.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|');
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    let (mut out, mut cur, mut code) = (Vec::new(), String::new(), false);
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cur.push('|');
                chars.next();
            }
            '`' => {
                code = !code;
                cur.push(c);
            }
            '|' if !code => out.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    out.push(cur.trim().to_string());
    out
}

/// Inline markup of one paragraph's text.
pub fn inline(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('`') {
            if let Some(end) = r.find('`') {
                out.push_str(&format!("<code>{}</code>", esc(&r[..end])));
                rest = &r[end + 1..];
                continue;
            }
        }
        if let Some(r) = rest.strip_prefix("**") {
            if let Some(end) = r.find("**") {
                out.push_str(&format!("<strong>{}</strong>", inline(&r[..end])));
                rest = &r[end + 2..];
                continue;
            }
        }
        if let Some(r) = rest.strip_prefix('*') {
            if let Some(end) = r.find('*') {
                let body = &r[..end];
                if !body.is_empty() && !body.starts_with(' ') && !body.ends_with(' ') {
                    out.push_str(&format!("<em>{}</em>", inline(body)));
                    rest = &r[end + 1..];
                    continue;
                }
            }
        }
        let c = rest.chars().next().unwrap_or_default();
        out.push_str(&esc(&c.to_string()));
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// `#` → `<h{1 + shift}>`, and so on.
pub fn to_html(markdown: &str, shift: usize) -> String {
    let lines: Vec<&str> = markdown.lines().collect();
    let mut out = String::new();
    blocks(&lines, shift, &mut out);
    out
}

fn blocks(lines: &[&str], shift: usize, out: &mut String) {
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if line.trim().is_empty() {
            i += 1;
        } else if line.starts_with('#') {
            let level = line.bytes().take_while(|&b| b == b'#').count();
            let h = (level + shift).min(6);
            let text = line[level..].trim();
            out.push_str(&format!("<h{h}>{}</h{h}>\n", inline(text)));
            i += 1;
        } else if indent(line) >= 4 {
            let start = i;
            while i < lines.len() && (indent(lines[i]) >= 4 || lines[i].trim().is_empty()) {
                i += 1;
            }
            while i > start && lines[i - 1].trim().is_empty() {
                i -= 1;
            }
            let base = lines[start..i]
                .iter()
                .filter(|l| !l.trim().is_empty())
                .map(|l| indent(l))
                .min()
                .unwrap_or(4);
            out.push_str("<pre>");
            for l in &lines[start..i] {
                out.push_str(&esc(l.get(base..).unwrap_or("")));
                out.push('\n');
            }
            out.push_str("</pre>\n");
        } else if table_starts(lines, i) {
            let start = i;
            while i < lines.len() && is_table_row(lines[i]) {
                i += 1;
            }
            table(&lines[start..i], out);
        } else if let Some((_, ordered)) = list_marker(line) {
            i = list(lines, i, ordered, shift, out);
        } else {
            let start = i;
            i += 1;
            while i < lines.len()
                && !lines[i].trim().is_empty()
                && !lines[i].starts_with('#')
                && !table_starts(lines, i)
                && list_marker(lines[i]).is_none()
            {
                i += 1;
            }
            let text: Vec<&str> = lines[start..i].iter().map(|l| l.trim()).collect();
            out.push_str(&format!("<p>{}</p>\n", inline(&text.join("\n"))));
        }
    }
}

fn table(rows: &[&str], out: &mut String) {
    out.push_str("<table>\n");
    for (n, row) in rows.iter().enumerate() {
        if n == 1 && row.chars().all(|c| matches!(c, '|' | '-' | ':' | ' ')) {
            continue;
        }
        let tag = if n == 0 { "th" } else { "td" };
        out.push_str("<tr>");
        for c in cells(row) {
            out.push_str(&format!("<{tag}>{}</{tag}>", inline(&c)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
}

/// One list from line `i`; returns the index after it.
fn list(lines: &[&str], mut i: usize, ordered: bool, shift: usize, out: &mut String) -> usize {
    let tag = if ordered { "ol" } else { "ul" };
    out.push_str(&format!("<{tag}>\n"));
    while i < lines.len() {
        let Some((width, o)) = list_marker(lines[i]) else {
            break;
        };
        if o != ordered {
            break;
        }
        let mut item = vec![&lines[i][width..]];
        i += 1;
        // Continuation: indented lines, and blank lines followed by one.
        while i < lines.len() {
            let l = lines[i];
            if l.trim().is_empty() {
                match lines[i + 1..].iter().find(|l| !l.trim().is_empty()) {
                    Some(next) if indent(next) >= width => {
                        item.push("");
                        i += 1;
                    }
                    _ => break,
                }
            } else if indent(l) > 0 {
                item.push(l.get(width.min(indent(l))..).unwrap_or(""));
                i += 1;
            } else {
                break;
            }
        }
        while i < lines.len() && lines[i].trim().is_empty() {
            // A blank line between items keeps the list going.
            match lines[i + 1..].iter().find(|l| !l.trim().is_empty()) {
                Some(next) if list_marker(next).is_some_and(|(_, o)| o == ordered) => i += 1,
                _ => break,
            }
        }
        let mut inner = String::new();
        blocks(&item, shift, &mut inner);
        // A one-paragraph item reads better without its <p>.
        let inner = match inner
            .strip_prefix("<p>")
            .and_then(|s| s.strip_suffix("</p>\n"))
        {
            Some(s) if !s.contains("<p>") => s.to_string(),
            _ => inner,
        };
        out.push_str(&format!("<li>{inner}</li>\n"));
    }
    out.push_str(&format!("</{tag}>\n"));
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_and_inlines() {
        let md = "# T\n\nA *b* `c|d` **e**.\n- one\n  two\n- three\n\nText.\n\n    code <x>\n\n| a | b |\n|---|---|\n| `x|y` | 2 |\n";
        let html = to_html(md, 1);
        assert!(html.contains("<h2>T</h2>"));
        assert!(html.contains("<p>A <em>b</em> <code>c|d</code> <strong>e</strong>.</p>"));
        assert!(html.contains("<ul>\n<li>one\ntwo</li>\n<li>three</li>\n</ul>"));
        assert!(html.contains("<pre>code &lt;x&gt;\n</pre>"));
        assert!(html.contains("<tr><td><code>x|y</code></td><td>2</td></tr>"));
    }

    #[test]
    fn a_line_starting_with_a_bar_is_text() {
        let html = to_html("- it takes\n  |u| ≤ 1, and more\n", 0);
        assert_eq!(html, "<ul>\n<li>it takes\n|u| ≤ 1, and more</li>\n</ul>\n");
    }

    #[test]
    fn code_inside_a_numbered_item() {
        let md = "1. **u** is known.\n   More text:\n\n       a = b\n\n   After.\n2. Next.\n";
        let html = to_html(md, 0);
        assert!(html.contains("<ol>\n<li><p><strong>u</strong> is known.\nMore text:</p>\n<pre>a = b\n</pre>\n<p>After.</p>\n</li>\n<li>Next.</li>\n</ol>"), "{html}");
    }
}
