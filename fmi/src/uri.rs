//! The `fmuResourceLocation` argument of `fmi2Instantiate`: a URI (RFC 3986) of the unpacked
//! `resources/` folder. Masters write it in several ways: `file:///abs/path`, `file:/abs/path`,
//! `file://localhost/abs/path`, with percent-escapes (`%20` for a space), and some pass a bare
//! absolute path. All of these are accepted.

use std::ffi::OsString;
use std::os::unix::ffi::OsStringExt;
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq)]
pub struct UriError(pub String);

impl std::fmt::Display for UriError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The local folder a resource location names.
pub fn resource_path(uri: &str) -> Result<PathBuf, UriError> {
    let path_part = if let Some(rest) = strip_prefix_ignore_case(uri, "file:") {
        if let Some(after) = rest.strip_prefix("//") {
            // file://host/path: only an empty host or localhost is local.
            let slash = after.find('/').unwrap_or(after.len());
            let host = &after[..slash];
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(UriError(format!(
                    "resource location '{uri}' names host '{host}'; only local file URIs are supported"
                )));
            }
            &after[slash..]
        } else {
            rest
        }
    } else if uri.starts_with('/') {
        uri
    } else {
        let scheme = uri.split(':').next().unwrap_or("");
        return Err(UriError(format!(
            "resource location '{uri}' is not a file URI (scheme '{scheme}'); expected file:///path/to/resources"
        )));
    };
    if !path_part.starts_with('/') {
        return Err(UriError(format!("resource location '{uri}' does not name an absolute path")));
    }
    Ok(PathBuf::from(OsString::from_vec(percent_decode(path_part, uri)?)))
}

/// `s` without an ASCII `prefix` matched case-insensitively. `get` rather than indexing: the
/// location is the master's text, and its first bytes may be part of a multi-byte character.
fn strip_prefix_ignore_case<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    s.get(..prefix.len()).filter(|head| head.eq_ignore_ascii_case(prefix)).map(|_| &s[prefix.len()..])
}

fn percent_decode(s: &str, uri: &str) -> Result<Vec<u8>, UriError> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                Some(b) => out.push(b),
                None => return Err(UriError(format!("resource location '{uri}' has a malformed percent-escape at byte {i}"))),
            }
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepted_forms() {
        let p = |s| resource_path(s).unwrap();
        assert_eq!(p("file:///tmp/a/resources"), PathBuf::from("/tmp/a/resources"));
        assert_eq!(p("file:/tmp/a/resources/"), PathBuf::from("/tmp/a/resources/"));
        assert_eq!(p("file://localhost/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("FILE:///tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("file:///tmp/with%20space/r%C3%A9s"), PathBuf::from("/tmp/with space/rés"));
        assert_eq!(p("file:///tmp/with space"), PathBuf::from("/tmp/with space"));
        assert_eq!(p("/tmp/plain"), PathBuf::from("/tmp/plain"));
    }

    #[test]
    fn rejected_forms_say_why() {
        assert!(resource_path("http://x/y").unwrap_err().0.contains("not a file URI"));
        assert!(resource_path("file://server/share").unwrap_err().0.contains("host 'server'"));
        assert!(resource_path("file:///a%2").unwrap_err().0.contains("percent-escape"));
        assert!(resource_path("file:relative").unwrap_err().0.contains("absolute"));
    }

    #[test]
    fn non_ascii_locations_are_errors_that_name_them_not_panics() {
        for uri in ["ééé/x", "é", "fi€", "file:ééé", "file://hôte/x"] {
            let e = resource_path(uri).unwrap_err();
            assert!(e.0.contains(uri), "{uri}: {e}");
        }
        assert_eq!(resource_path("file:///tmp/é").unwrap(), PathBuf::from("/tmp/é"));
    }
}
