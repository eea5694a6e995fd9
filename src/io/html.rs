//! Text ⇒ one self-contained HTML page: escaping, tables, inline SVG figures, and the
//! page around them with a Content-Security-Policy that lets nothing load.
//!
//! The pages open from `file://` with no network: no external style sheet, font, script
//! or image, only what is inlined. Nothing here knows the robot or the simulation.

use std::fmt::Write as _;

/// The policy of every page: no request of any kind; inline scripts and styles only
/// (`viewer/FORMAT.md`, "Embedding").
pub const CONTENT_SECURITY_POLICY: &str =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:";

const STYLE: &str = "\
body{font:14px/1.4 system-ui,-apple-system,'Segoe UI',sans-serif;margin:8px 16px;color:#1d2330;background:#fff}
h1{font-size:20px;margin:4px 0}h2{font-size:16px;margin:22px 0 6px}
p.outcome{font-size:13px;color:#374151;margin:4px 0 10px}
.answer{display:flex;flex-wrap:wrap;gap:8px;margin:8px 0}
.tile{border:1px solid #d1d5db;border-left:5px solid #9ca3af;border-radius:4px;padding:4px 10px;font-size:14px;min-width:150px;background:#fafbfc}
.tile.pass{border-left-color:#17803d;color:inherit;font-weight:400}.tile.fail{border-left-color:#c5221f;color:inherit;font-weight:400}
.tile b{display:block;font-size:13px;color:#4b5563;font-weight:600}.tile .v{display:block;font-size:17px;font-weight:600;font-variant-numeric:tabular-nums}
.tile .l{display:block;font-size:13px;color:#4b5563}
.pass{color:#17803d;font-weight:600}.fail{color:#c5221f;font-weight:600}.na{color:#6b7280}
table{border-collapse:collapse;margin:4px 0}
th,td{border:1px solid #d3d7de;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f2f5}td.n{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:10px 0}figure svg{max-width:100%;height:auto;display:block}
figcaption{color:#4b5563;font-size:12px}
.note{color:#4b5563;font-size:12px}
";

/// `text` with `&`, `<`, `>` and `"` escaped, for element content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// One table cell: text (escaped) with an optional class (`n` for numbers, `pass`, `fail`,
/// `na`) and an optional link (a relative path to another local page).
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    pub text: String,
    pub class: Option<&'static str>,
    pub href: Option<String>,
}

impl Cell {
    pub fn text(text: impl Into<String>) -> Cell {
        Cell { text: text.into(), class: None, href: None }
    }
    pub fn number(text: impl Into<String>) -> Cell {
        Cell { text: text.into(), class: Some("n"), href: None }
    }
    pub fn class(text: impl Into<String>, class: &'static str) -> Cell {
        Cell { text: text.into(), class: Some(class), href: None }
    }
    pub fn link(text: impl Into<String>, href: impl Into<String>) -> Cell {
        Cell { text: text.into(), class: None, href: Some(href.into()) }
    }
}

/// A table with a header row; the cells are escaped.
pub fn table(header: &[&str], rows: &[Vec<Cell>]) -> String {
    let mut out = String::from("<table>\n<tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr>\n");
    for row in rows {
        out.push_str("<tr>");
        for cell in row {
            match cell.class {
                Some(class) => {
                    let _ = write!(out, "<td class=\"{class}\">");
                }
                None => out.push_str("<td>"),
            }
            match &cell.href {
                Some(href) => {
                    let _ = write!(out, "<a href=\"{}\">{}</a>", escape(href), escape(&cell.text));
                }
                None => out.push_str(&escape(&cell.text)),
            }
            out.push_str("</td>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    out
}

/// An SVG figure inlined with its file name as caption. The SVG is dacr's own (from
/// `io::plot`), which escapes its text; an XML declaration before `<svg` is dropped.
pub fn figure(name: &str, svg: &str) -> String {
    let start = svg.find("<svg").unwrap_or(0);
    format!("<figure>\n{}\n<figcaption>{}</figcaption>\n</figure>\n", svg[start..].trim_end(), escape(name))
}

/// A whole page: `title` (escaped) in the head, `body` (HTML) as it is.
pub fn page(title: &str, body: &str) -> String {
    let mut out = String::with_capacity(body.len() + 2048);
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    let _ = writeln!(out, "<meta http-equiv=\"Content-Security-Policy\" content=\"{CONTENT_SECURITY_POLICY}\">");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(out, "<title>{}</title>", escape(title));
    let _ = writeln!(out, "<style>\n{STYLE}</style>\n</head>\n<body>");
    out.push_str(body);
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_in_text_is_escaped() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
    }

    #[test]
    fn a_page_loads_nothing_and_tables_escape_their_cells() {
        let html = page("run <1>", &table(&["a", "b"], &[vec![Cell::number("1.5"), Cell::class("<x>", "fail")]]));
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<title>run &lt;1&gt;</title>"));
        assert!(
            html.contains(&format!("http-equiv=\"Content-Security-Policy\" content=\"{CONTENT_SECURITY_POLICY}\""))
        );
        assert!(html.contains("<td class=\"n\">1.5</td><td class=\"fail\">&lt;x&gt;</td>"), "{html}");
        let linked = table(&["run"], &[vec![Cell::link("0001", "../runs/0001/report.html")]]);
        assert!(linked.contains("<td><a href=\"../runs/0001/report.html\">0001</a></td>"), "{linked}");
        for external in ["src=", "href=", "@import", "url("] {
            assert!(!html.contains(external), "the page refers to something outside: {external}");
        }
    }

    #[test]
    fn a_figure_drops_an_xml_declaration() {
        let f = figure("a.svg", "<?xml version=\"1.0\"?>\n<svg width=\"1\"></svg>\n");
        assert!(f.starts_with("<figure>\n<svg width=\"1\"></svg>\n<figcaption>a.svg</figcaption>"), "{f}");
    }
}
