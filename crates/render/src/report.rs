//! A self-contained HTML report: a title, then sections each with a heading, a one-line caption
//! saying what it shows, and any number of images (PNG embedded as base64 `data:` URIs, or SVG
//! inlined), tables and preformatted text. The file needs no network and no other file to be viewed:
//! no external stylesheet, script, font or image.

use crate::image::Image;
use crate::RenderError;
use base64::Engine;
use std::path::Path;

/// One block of a section.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Block {
    /// A PNG image (its bytes) with alternative text.
    Png {
        /// Alternative text (also shown under the image).
        alt: String,
        /// The PNG file's bytes.
        bytes: Vec<u8>,
    },
    /// An SVG document, inlined.
    Svg {
        /// The SVG text (as produced by the plots of this crate).
        svg: String,
    },
    /// A table: an optional header row and rows of cells.
    Table {
        /// Column headings (may be empty).
        header: Vec<String>,
        /// Rows of cells.
        rows: Vec<Vec<String>>,
    },
    /// Preformatted text (monospace, whitespace kept).
    Pre(String),
    /// A paragraph of text.
    Text(String),
}

/// A section: heading, one-line caption, blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// One line saying what the section shows.
    pub caption: String,
    /// Images, tables and text, in order.
    pub blocks: Vec<Block>,
}

impl Section {
    /// An empty section.
    pub fn new(heading: impl Into<String>, caption: impl Into<String>) -> Section {
        Section {
            heading: heading.into(),
            caption: caption.into(),
            blocks: Vec::new(),
        }
    }

    /// Add a PNG given by its bytes.
    pub fn png(mut self, alt: impl Into<String>, bytes: Vec<u8>) -> Section {
        self.blocks.push(Block::Png {
            alt: alt.into(),
            bytes,
        });
        self
    }

    /// Add an image, encoded as PNG.
    ///
    /// # Errors
    /// [`RenderError::Encode`] if encoding fails.
    pub fn image(self, alt: impl Into<String>, image: &Image) -> Result<Section, RenderError> {
        Ok(self.png(alt, image.to_png()?))
    }

    /// Add a PNG read from a file.
    ///
    /// # Errors
    /// [`RenderError::Io`] if the file cannot be read, [`RenderError::InvalidInput`] if it is not a
    /// PNG.
    pub fn png_file(self, alt: impl Into<String>, path: &Path) -> Result<Section, RenderError> {
        let bytes = std::fs::read(path).map_err(|source| RenderError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        if !bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
            return Err(RenderError::invalid(format!(
                "{}: not a PNG file",
                path.display()
            )));
        }
        Ok(self.png(alt, bytes))
    }

    /// Add an inline SVG.
    pub fn svg(mut self, svg: impl Into<String>) -> Section {
        self.blocks.push(Block::Svg { svg: svg.into() });
        self
    }

    /// Add a two-column table of `(key, value)` rows.
    pub fn key_values<K: Into<String>, V: Into<String>>(
        mut self,
        rows: impl IntoIterator<Item = (K, V)>,
    ) -> Section {
        self.blocks.push(Block::Table {
            header: Vec::new(),
            rows: rows
                .into_iter()
                .map(|(k, v)| vec![k.into(), v.into()])
                .collect(),
        });
        self
    }

    /// Add a table with a header row.
    pub fn table(mut self, header: Vec<String>, rows: Vec<Vec<String>>) -> Section {
        self.blocks.push(Block::Table { header, rows });
        self
    }

    /// Add preformatted text.
    pub fn pre(mut self, text: impl Into<String>) -> Section {
        self.blocks.push(Block::Pre(text.into()));
        self
    }

    /// Add a paragraph.
    pub fn text(mut self, text: impl Into<String>) -> Section {
        self.blocks.push(Block::Text(text.into()));
        self
    }
}

/// A report: a title, an optional introduction, sections.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Title (the page's `<title>` and its first heading).
    pub title: String,
    /// A paragraph under the title.
    pub intro: Option<String>,
    /// The sections, in order.
    pub sections: Vec<Section>,
}

/// Escape `&`, `<`, `>`, `"` and `'` for HTML text and attribute values.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str =
    "body{font-family:-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;max-width:1100px;\
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em;border-bottom:1px solid #ddd;padding-bottom:.3em}\
h2{font-size:1.3em;margin-top:2em}\
p.caption{color:#555;font-style:italic;margin-top:-.4em}\
figure{margin:1em 0}figure img,figure svg{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{color:#666;font-size:.9em}\
table{border-collapse:collapse;margin:1em 0;font-size:.95em}\
td,th{border:1px solid #ddd;padding:.3em .7em;text-align:left}th{background:#f6f6f6}\
td{font-variant-numeric:tabular-nums}\
pre{background:#f7f7f7;padding:.8em;overflow-x:auto;font-size:.85em}";

impl Report {
    /// An empty report with this title.
    pub fn new(title: impl Into<String>) -> Report {
        Report {
            title: title.into(),
            intro: None,
            sections: Vec::new(),
        }
    }

    /// Set the introduction paragraph.
    pub fn intro(mut self, text: impl Into<String>) -> Report {
        self.intro = Some(text.into());
        self
    }

    /// Append a section.
    pub fn section(mut self, section: Section) -> Report {
        self.sections.push(section);
        self
    }

    /// Append a section in place.
    pub fn push(&mut self, section: Section) {
        self.sections.push(section);
    }

    /// The HTML document: one file, inline CSS, images as `data:image/png;base64,` URIs, SVG inline.
    /// All text is escaped. Cost linear in the size of the content.
    pub fn to_html(&self) -> String {
        let b64 = base64::engine::general_purpose::STANDARD;
        let mut h = String::new();
        h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        h.push_str(&format!("<title>{}</title>\n", escape_html(&self.title)));
        h.push_str(&format!("<style>{STYLE}</style>\n</head>\n<body>\n"));
        h.push_str(&format!("<h1>{}</h1>\n", escape_html(&self.title)));
        if let Some(i) = &self.intro {
            h.push_str(&format!("<p>{}</p>\n", escape_html(i)));
        }
        for (k, s) in self.sections.iter().enumerate() {
            h.push_str(&format!(
                "<section id=\"s{}\">\n<h2>{}</h2>\n<p class=\"caption\">{}</p>\n",
                k + 1,
                escape_html(&s.heading),
                escape_html(&s.caption)
            ));
            for b in &s.blocks {
                match b {
                    Block::Png { alt, bytes } => {
                        let a = escape_html(alt);
                        h.push_str(&format!(
                            "<figure><img alt=\"{a}\" src=\"data:image/png;base64,{}\"><figcaption>{a}</figcaption></figure>\n",
                            b64.encode(bytes)
                        ));
                    }
                    Block::Svg { svg } => {
                        // Drop an XML declaration: it is not allowed inside HTML.
                        let body = match svg.find("<svg") {
                            Some(i) => &svg[i..],
                            None => svg.as_str(),
                        };
                        // Inline SVG in HTML needs no namespace declaration; leaving it out keeps
                        // the file free of any URL.
                        let body = body
                            .replace(" xmlns=\"http://www.w3.org/2000/svg\"", "")
                            .replace(" xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "");
                        h.push_str("<figure>");
                        h.push_str(&body);
                        h.push_str("</figure>\n");
                    }
                    Block::Table { header, rows } => {
                        h.push_str("<table>\n");
                        if !header.is_empty() {
                            h.push_str("<tr>");
                            for c in header {
                                h.push_str(&format!("<th>{}</th>", escape_html(c)));
                            }
                            h.push_str("</tr>\n");
                        }
                        for r in rows {
                            h.push_str("<tr>");
                            for c in r {
                                h.push_str(&format!("<td>{}</td>", escape_html(c)));
                            }
                            h.push_str("</tr>\n");
                        }
                        h.push_str("</table>\n");
                    }
                    Block::Pre(t) => h.push_str(&format!("<pre>{}</pre>\n", escape_html(t))),
                    Block::Text(t) => h.push_str(&format!("<p>{}</p>\n", escape_html(t))),
                }
            }
            h.push_str("</section>\n");
        }
        h.push_str("</body>\n</html>\n");
        h
    }

    /// Write the HTML to `path` atomically (a temporary file in the same directory, then a rename).
    ///
    /// # Errors
    /// [`RenderError::Io`] naming `path`.
    pub fn write(&self, path: &Path) -> Result<(), RenderError> {
        crate::io::write_atomic(path, self.to_html().as_bytes())
    }
}
