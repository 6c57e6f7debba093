//! `fmi2Instantiate`'s resourceLocation: a `file:` URI, to a local path.

use std::path::PathBuf;

/// Parses `file:///p`, `file:/p` and `file://localhost/p`, percent-decoding
/// the path. Other hosts and schemes are refused with a reason.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("'{uri}' is not a file: URI"))?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        // file://host/path: only an empty host or localhost is local.
        let slash = after.find('/').unwrap_or(after.len());
        let host = &after[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!("'{uri}' names the remote host '{host}'"));
        }
        &after[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("'{uri}' has no absolute path"));
    }
    let decoded = percent_decode(path).ok_or_else(|| format!("'{uri}' has a bad %-escape"))?;
    let text = String::from_utf8(decoded).map_err(|_| format!("'{uri}' is not UTF-8"))?;
    Ok(PathBuf::from(text))
}

fn percent_decode(s: &str) -> Option<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3)?;
            let text = std::str::from_utf8(hex).ok()?;
            out.push(u8::from_str_radix(text, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_and_percent_decoding() {
        let p = PathBuf::from("/tmp/my fmu/resources");
        assert_eq!(
            file_uri_to_path("file:///tmp/my%20fmu/resources").unwrap(),
            p
        );
        assert_eq!(file_uri_to_path("file:/tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(
            file_uri_to_path("file://localhost/tmp/my%20fmu/resources").unwrap(),
            p
        );
        assert_eq!(
            file_uri_to_path("file:///C%C3%A9/x").unwrap(),
            PathBuf::from("/Cé/x")
        );
    }

    #[test]
    fn refusals() {
        assert!(file_uri_to_path("http://x/y").is_err());
        assert!(file_uri_to_path("file://server/share").is_err());
        assert!(file_uri_to_path("file:relative").is_err());
        assert!(file_uri_to_path("file:///bad%2").is_err());
        assert!(file_uri_to_path("file:///bad%zz").is_err());
        assert!(file_uri_to_path("file:///%ff").is_err());
    }
}
