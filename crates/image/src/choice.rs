//! The words of an option that takes one of a few names (`--light-units`,
//! `light_units=`, `--png-transform`, …): one parser and one message for
//! the command line and the Python keyword arguments alike.

/// The value `s` names among `choices`; else an error listing them:
/// "must be 'a' or 'b', not \"c\"" (the caller puts the option's name
/// before it).
pub fn one_of<T: Copy>(s: &str, choices: &[(&'static str, T)]) -> Result<T, String> {
    if let Some(&(_, value)) = choices.iter().find(|(name, _)| *name == s) {
        return Ok(value);
    }
    let names: Vec<String> = choices.iter().map(|(name, _)| format!("'{name}'")).collect();
    let listed = match names.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => "nothing".to_string(),
    };
    Err(format!("must be {listed}, not {s:?}"))
}

/// The name of `value` among `choices` ("" where it has none).
#[must_use]
pub fn name_of<T: Copy + PartialEq>(value: T, choices: &[(&'static str, T)]) -> &'static str {
    choices.iter().find(|(_, v)| *v == value).map_or("", |(name, _)| name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_the_message_listing_them() {
        let choices = [("a", 1), ("b", 2), ("c", 3)];
        assert_eq!(one_of("b", &choices), Ok(2));
        assert_eq!(one_of("B", &choices), Err("must be 'a', 'b' or 'c', not \"B\"".to_string()));
        assert_eq!(one_of("x", &choices[..2]), Err("must be 'a' or 'b', not \"x\"".to_string()));
        assert_eq!(name_of(3, &choices), "c");
    }
}
