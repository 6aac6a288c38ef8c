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

/// Gives an enum of option values its words: `CHOICES`, `name()`,
/// `FromStr` (the error lists the words, [`one_of`]) and `Display` (the
/// word). `option_words!(PngTransform, "--png-transform, png_transform=", [("srgb", Srgb), …])`.
#[macro_export]
macro_rules! option_words {
    ($ty:ident, $doc:literal, [$(($word:literal, $variant:ident)),+ $(,)?]) => {
        impl $ty {
            #[doc = concat!("The option's words (", $doc, ").")]
            pub const CHOICES: &'static [(&'static str, $ty)] = &[$(($word, $ty::$variant)),+];

            /// The option's word for this value.
            #[must_use]
            pub fn name(self) -> &'static str {
                $crate::choice::name_of(self, Self::CHOICES)
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = String;

            /// One of the words; the error lists them.
            fn from_str(s: &str) -> Result<Self, String> {
                $crate::choice::one_of(s, Self::CHOICES)
            }
        }

        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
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
