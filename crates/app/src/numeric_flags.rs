//! Numeric flags and a leading minus. clap reads `--fps -24` as the flag
//! `--fps` followed by an unknown flag `-2`; every numeric flag here takes a
//! value that starts with `-`, so that a negative one is refused by name:
//! "`--fps` must be positive (got -24)", a usage error (exit 2).
use clap::error::{ContextKind, ContextValue, ErrorKind};

/// The numeric flags (clap ids) of every subcommand that must not be
/// negative, and whether 0 is allowed. `--time` and `compare --exposure`
/// take negative values and are not listed.
pub const NUMERIC_FLAGS: [(&str, Sign); 16] = [
    ("width", Sign::Positive),
    ("height", Sign::Positive),
    ("spp", Sign::Positive),
    ("threads", Sign::Positive),
    ("max_memory", Sign::Positive),
    ("fps", Sign::Positive),
    ("tiles", Sign::Positive),
    ("max_parallel", Sign::Positive),
    ("threshold", Sign::Positive),
    ("scene_index", Sign::NonNegative),
    ("frame", Sign::NonNegative),
    ("frames", Sign::NonNegative),
    ("tile", Sign::NonNegative),
    ("ignore_edges", Sign::NonNegative),
    ("camera", Sign::Index),
    ("animation", Sign::Index),
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sign {
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// A name or an index ≥ 0: only a value that is a negative number is
    /// refused (a name may start with `-`).
    Index,
}

/// Whether `value` (which starts with `-`) breaks the rule of `sign`.
fn breaks(sign: Sign, value: &str) -> bool {
    sign != Sign::Index || value.trim().parse::<f64>().is_ok()
}

fn sign_of(id: &str) -> Option<Sign> {
    NUMERIC_FLAGS.iter().find(|(name, _)| *name == id).map(|&(_, s)| s)
}

/// `command` with every numeric flag (of every subcommand) taking values
/// that start with `-`.
pub fn accept_leading_minus(command: clap::Command) -> clap::Command {
    command
        .mut_args(|a| if sign_of(a.get_id().as_str()).is_some() { a.allow_hyphen_values(true) } else { a })
        .mut_subcommands(accept_leading_minus)
}

/// "`--fps` must be positive (got -24)" for a flag `flag` (as `--fps`)
/// given a value `value` that starts with `-`.
pub fn message(flag: &str, sign: Sign, value: &str) -> String {
    match sign {
        Sign::Positive => format!("`{flag}` must be positive (got {value})"),
        Sign::NonNegative => format!("`{flag}` must not be negative (got {value})"),
        Sign::Index => format!("`{flag}` must be a name or an index >= 0 (got {value})"),
    }
}

/// A clap error about a numeric flag's value that starts with `-`, said
/// as [`message`]; `None` for any other error.
pub fn rewrite_error(command: &clap::Command, e: &clap::Error) -> Option<String> {
    if !matches!(e.kind(), ErrorKind::ValueValidation | ErrorKind::InvalidValue) {
        return None;
    }
    let (Some(ContextValue::String(arg)), Some(ContextValue::String(value))) =
        (e.get(ContextKind::InvalidArg), e.get(ContextKind::InvalidValue))
    else {
        return None;
    };
    if !value.trim_start().starts_with('-') {
        return None;
    }
    // "--fps <F>" → "--fps"; its id from any subcommand's args.
    let flag = arg.split_whitespace().next()?;
    let sign = find(command, flag.trim_start_matches('-'))?;
    Some(message(flag, sign, value))
}

fn find(command: &clap::Command, long: &str) -> Option<Sign> {
    command
        .get_arguments()
        .find(|a| a.get_long() == Some(long))
        .and_then(|a| sign_of(a.get_id().as_str()))
        .or_else(|| command.get_subcommands().find_map(|c| find(c, long)))
}

/// A numeric flag whose value parsed (a float such as `--threshold -0.5`)
/// but is negative, or zero where it must be positive, as [`message`].
pub fn check_matches(command: &clap::Command, matches: &clap::ArgMatches) -> Result<(), String> {
    for arg in command.get_arguments() {
        let id = arg.get_id().as_str();
        let (Some(sign), Some(long)) = (sign_of(id), arg.get_long()) else { continue };
        if matches.value_source(id) != Some(clap::parser::ValueSource::CommandLine) {
            continue;
        }
        for raw in matches.get_raw(id).into_iter().flatten() {
            let value = raw.to_string_lossy();
            if value.trim_start().starts_with('-') && breaks(sign, &value) {
                return Err(message(&format!("--{long}"), sign, &value));
            }
        }
    }
    match matches.subcommand() {
        Some((name, sub)) => match command.find_subcommand(name) {
            Some(c) => check_matches(c, sub),
            None => Ok(()),
        },
        None => Ok(()),
    }
}
