//! `report.html`, the page a person reads after a run (`run`) or a sweep
//! (`sweep`): one self-contained page per output folder, polyglot XHTML5
//! (well-formed XML, so that a strict parser reads it, and HTML a browser
//! reads), with inline CSS, no script and no address outside the folder:
//! every image and link names a file beside the page.

pub mod run;
pub mod sweep;

use std::fmt::Write as _;
use std::path::Path;

/// The page's style sheet: one column, readable type, tables with rules.
const CSS: &str = "body{font-family:'DejaVu Sans',sans-serif;max-width:1120px;margin:24px auto;\
padding:0 16px;color:#222;line-height:1.45}h1{font-size:1.6em}h2{font-size:1.25em;\
border-bottom:1px solid #ccc;padding-bottom:4px;margin-top:2em}table{border-collapse:collapse;\
margin:8px 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}\
th{background:#f2f2f2}td.n{text-align:right;font-variant-numeric:tabular-nums}figure{margin:16px 0}\
img{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-size:.92em;color:#444}\
pre{background:#f6f6f6;padding:8px;overflow-x:auto;font-size:.85em}nav a{margin-right:1em}\
ul.files{columns:3}code{font-size:.92em}";

/// Text with `&`, `<`, `>` and quotes escaped (element text and attribute
/// values alike).
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            // Control characters are not allowed in XML.
            c if (c as u32) < 0x20 && !matches!(c, '\n' | '\t') => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// A page under construction.
pub struct Page {
    html: String,
}

impl Page {
    pub fn new(title: &str) -> Page {
        let mut html = String::new();
        let _ = write!(
            html,
            "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n\
             <meta charset=\"utf-8\"/>\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            esc(title),
            esc(title)
        );
        Page { html }
    }

    /// Markup as it is (the caller escapes).
    pub fn raw(&mut self, s: &str) -> &mut Page {
        self.html.push_str(s);
        self
    }

    pub fn h2(&mut self, id: &str, title: &str) -> &mut Page {
        let _ = writeln!(self.html, "<h2 id=\"{}\">{}</h2>", esc(id), esc(title));
        self
    }

    pub fn p(&mut self, text: &str) -> &mut Page {
        let _ = writeln!(self.html, "<p>{}</p>", esc(text));
        self
    }

    /// A picture of `w × h` pixels with its caption; `also` links further
    /// files (name, what).
    pub fn figure(
        &mut self,
        src: &str,
        w: u32,
        h: u32,
        alt: &str,
        caption: &str,
        also: &[(&str, &str)],
    ) {
        let mut links = String::new();
        for (f, what) in also {
            let _ = write!(links, " <a href=\"{}\">{}</a>", esc(f), esc(what));
        }
        let _ = writeln!(
            self.html,
            "<figure><img src=\"{}\" width=\"{w}\" height=\"{h}\" alt=\"{}\"/>\
             <figcaption>{}{links}</figcaption></figure>",
            esc(src),
            esc(alt),
            esc(caption)
        );
    }

    /// A table: a header row, then rows of cells; cells that parse as
    /// numbers are right-aligned.
    pub fn table(&mut self, head: &[&str], rows: &[Vec<String>]) {
        self.html.push_str("<table>\n<tr>");
        for h in head {
            let _ = write!(self.html, "<th>{}</th>", esc(h));
        }
        self.html.push_str("</tr>\n");
        for r in rows {
            self.html.push_str("<tr>");
            for c in r {
                let class = if c.trim().parse::<f64>().is_ok() {
                    " class=\"n\""
                } else {
                    ""
                };
                let _ = write!(self.html, "<td{class}>{}</td>", esc(c));
            }
            self.html.push_str("</tr>\n");
        }
        self.html.push_str("</table>\n");
    }

    /// A two-column table of (name, value).
    pub fn facts(&mut self, rows: &[(&str, String)]) {
        self.html.push_str("<table>\n");
        for (k, v) in rows {
            let _ = writeln!(self.html, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
        }
        self.html.push_str("</table>\n");
    }

    /// Links to the files of `dir` whose names `pick` accepts, sorted.
    pub fn file_list(&mut self, dir: &Path, pick: impl Fn(&str) -> bool) {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| pick(n))
            .collect();
        names.sort();
        if names.is_empty() {
            self.html.push_str("<p>(none)</p>\n");
            return;
        }
        self.html.push_str("<ul class=\"files\">\n");
        for n in names {
            let _ = writeln!(self.html, "<li><a href=\"{0}\">{0}</a></li>", esc(&n));
        }
        self.html.push_str("</ul>\n");
    }

    /// The finished page.
    pub fn finish(mut self) -> String {
        self.html.push_str("</body>\n</html>\n");
        self.html
    }
}

/// The median of `v` (the mean of the middle two for an even count; NaN
/// for none).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| !x.is_nan());
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The columns of a CSV text with a header line, by name: each the values
/// of its rows parsed as numbers (NaN where a cell is not one).
pub fn csv_columns(text: &str, names: &[&str]) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let idx: Vec<Option<usize>> = names
        .iter()
        .map(|n| head.iter().position(|h| h == n))
        .collect();
    let mut cols = vec![Vec::new(); names.len()];
    for l in lines.filter(|l| !l.is_empty()) {
        let cells: Vec<&str> = l.split(',').collect();
        for (c, i) in cols.iter_mut().zip(&idx) {
            c.push(
                i.and_then(|i| cells.get(i))
                    .and_then(|s| s.parse::<f64>().ok())
                    .unwrap_or(f64::NAN),
            );
        }
    }
    cols
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_covers_markup_and_quotes() {
        assert_eq!(
            esc("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;"
        );
    }

    #[test]
    fn csv_columns_read_by_name() {
        let c = csv_columns("a,b,c\n1,x,3\n4,5,6\n", &["c", "b", "z"]);
        assert_eq!(c[0], vec![3.0, 6.0]);
        assert!(c[1][0].is_nan() && c[1][1] == 5.0);
        assert!(c[2].iter().all(|v| v.is_nan()));
        assert_eq!(median(vec![3.0, 1.0, 2.0, 10.0]), 2.5);
    }
}
