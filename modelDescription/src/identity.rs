//! Whose FMU it is: the authors, the licence and the copyright, read from
//! the model crate's `Cargo.toml` (`[package]` and `[package.metadata.fmu]`)
//! by `cargo fmu build`. The exporter's own identity appears only in
//! `generationTool`.

/// The identity of one model, as its crate declares it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Identity {
    /// `[package] authors`; the XML's `author` attribute, left out if empty.
    pub authors: Vec<String>,
    /// `[package] license`, an SPDX expression (or the `license-file` name).
    pub license: String,
    /// `[package.metadata.fmu] copyright`, else "Copyright (c) " and the
    /// authors; the XML's `copyright`, left out if empty.
    pub copyright: String,
    /// The model's own licence files (name, text), shipped first in
    /// `documentation/licenses/`.
    pub licence_files: Vec<(String, Vec<u8>)>,
}

impl Identity {
    /// The copyright line: the declared one, else one made from the authors.
    pub fn copyright_or_authors(copyright: Option<&str>, authors: &[String]) -> String {
        match copyright {
            Some(c) => c.trim().to_string(),
            None if authors.is_empty() => String::new(),
            None => format!("Copyright (c) {}", authors.join(", ")),
        }
    }

    /// The names of the model's licence files, for the documentation's text.
    pub fn licence_names(&self) -> Vec<&str> {
        self.licence_files.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// "MIT OR Apache-2.0", or "an unstated licence" when the crate says none.
    pub fn license_text(&self) -> &str {
        if self.license.trim().is_empty() {
            "an unstated licence"
        } else {
            self.license.trim()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_copyright_comes_from_the_authors_when_not_declared() {
        let a = vec!["Ada <ada@example.org>".to_string(), "Bob".to_string()];
        assert_eq!(
            Identity::copyright_or_authors(None, &a),
            "Copyright (c) Ada <ada@example.org>, Bob"
        );
        assert_eq!(
            Identity::copyright_or_authors(Some(" (c) 2030 X "), &a),
            "(c) 2030 X"
        );
        assert_eq!(Identity::copyright_or_authors(None, &[]), "");
    }
}
