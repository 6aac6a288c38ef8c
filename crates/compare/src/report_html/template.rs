//! Filling the page template: `{{NAME}}` markers replaced in one pass, so
//! that inserted text (a file name with braces, say) is never read again as
//! a marker.

/// `template` with every `{{NAME}}` replaced by `value(NAME)`; `None` for
/// an unknown name, so that a misspelt marker is an error, not a blank.
pub(crate) fn fill<'a>(template: &str, mut value: impl FnMut(&str) -> Option<&'a str>) -> Result<String, String> {
    let mut out = String::with_capacity(template.len());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let after = &rest[start + 2..];
        let end = after.find("}}").ok_or("a {{ without }} in the template")?;
        let name = &after[..end];
        out.push_str(value(name).ok_or_else(|| format!("no value for {{{{{name}}}}}"))?);
        rest = &after[end + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::fill;

    #[test]
    fn markers_are_replaced_once() {
        let got = fill("<{{A}}|{{B}}>", |n| match n {
            "A" => Some("{{B}}"),
            "B" => Some("b"),
            _ => None,
        });
        assert_eq!(got.unwrap(), "<{{B}}|b>");
    }

    #[test]
    fn unknown_and_open_markers_are_errors() {
        assert!(fill("{{C}}", |_| None).unwrap_err().contains("{{C}}"));
        assert!(fill("x {{A", |_| Some("")).is_err());
    }
}
