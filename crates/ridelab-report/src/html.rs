//! The HTML side of a report: a small Markdown-subset inline converter and the page
//! around the body (one self-contained file: inline CSS, inline SVG, no scripts, no
//! network).
//!
//! Inline syntax understood (the only one the report's text uses): `` `code` ``,
//! `**bold**`, `*emphasis*` (a `*` followed by a non-space) and `[text](url)`.

/// Escape text for HTML.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// Convert one line of inline Markdown to HTML.
pub fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            out.push_str("<code>");
            out.push_str(&escape(part));
            out.push_str("</code>");
        } else {
            out.push_str(&emphasis(&links(part)));
        }
    }
    out
}

/// `[text](url)` → a link; the rest escaped.
fn links(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(open) = rest.find('[') {
        let after = &rest[open + 1..];
        let Some(close) = after.find("](") else {
            break;
        };
        let Some(end) = after[close + 2..].find(')') else {
            break;
        };
        let text = &after[..close];
        let url = &after[close + 2..close + 2 + end];
        out.push_str(&escape(&rest[..open]));
        out.push_str(&format!("<a href=\"{}\">{}</a>", escape(url), escape(text)));
        rest = &after[close + 2 + end + 1..];
    }
    out.push_str(&escape(rest));
    out
}

/// `**bold**` and `*emphasis*` on already escaped text.
fn emphasis(s: &str) -> String {
    let mut out = String::new();
    let mut bold = false;
    let mut em = false;
    let chars: Vec<char> = s.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        if chars[i] == '*' && chars.get(i + 1) == Some(&'*') {
            out.push_str(if bold { "</strong>" } else { "<strong>" });
            bold = !bold;
            i += 2;
            continue;
        }
        if chars[i] == '*' {
            let next = chars.get(i + 1).copied().unwrap_or(' ');
            let prev = if i > 0 { chars[i - 1] } else { ' ' };
            if !em && !next.is_whitespace() {
                out.push_str("<em>");
                em = true;
                i += 1;
                continue;
            }
            if em && !prev.is_whitespace() {
                out.push_str("</em>");
                em = false;
                i += 1;
                continue;
            }
        }
        out.push(chars[i]);
        i += 1;
    }
    if em {
        out.push_str("</em>");
    }
    if bold {
        out.push_str("</strong>");
    }
    out
}

/// The stylesheet.
const CSS: &str = r#"
:root { color-scheme: light; }
body { font-family: -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
       margin: 0; background: #f4f5f7; color: #1d1f23; line-height: 1.5; }
main { max-width: 1180px; margin: 0 auto; padding: 24px 32px 64px; background: #fff;
       box-shadow: 0 0 12px rgba(0,0,0,.06); }
h1 { font-size: 1.9em; margin: .4em 0 .2em; }
h2 { font-size: 1.45em; margin-top: 1.8em; border-bottom: 2px solid #e3e6ea; padding-bottom: .2em; }
h3 { font-size: 1.15em; margin-top: 1.4em; }
code { font-family: "SFMono-Regular", Consolas, "Liberation Mono", monospace; font-size: .92em;
       background: #f1f3f5; padding: 0 .25em; border-radius: 3px; }
pre { background: #f1f3f5; padding: 10px 14px; border-radius: 4px; overflow-x: auto; }
pre code { background: none; padding: 0; }
table { border-collapse: collapse; margin: .8em 0 1.2em; font-size: .93em; }
th, td { border: 1px solid #d5d9de; padding: 4px 9px; vertical-align: top; }
th { background: #eef1f4; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr:nth-child(even) td { background: #fafbfc; }
figure { margin: 1.2em 0 1.8em; }
figure svg { width: 100%; height: auto; display: block; border: 1px solid #e3e6ea; }
figcaption { font-size: .92em; color: #444; margin-top: .4em; }
.note { border-left: 4px solid #e0a800; background: #fff8e1; padding: 8px 14px; margin: 1em 0; }
nav.toc { background: #f7f8fa; border: 1px solid #e3e6ea; padding: 6px 18px; margin: 1em 0; }
nav.toc ol { margin: .3em 0; }
"#;

/// The whole page.
pub fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n{body}</main>\n</body>\n</html>\n",
        escape(title)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_markdown() {
        assert_eq!(
            inline("a `x < y` and **b** & [c](d.svg)"),
            "a <code>x &lt; y</code> and <strong>b</strong> &amp; <a href=\"d.svg\">c</a>"
        );
        assert_eq!(
            inline("*the paper* says 2 * 3"),
            "<em>the paper</em> says 2 * 3"
        );
        assert_eq!(inline("k1 × k2"), "k1 × k2");
    }
}
