//! The spelled names of settings (solvers, frames, integrators, …): one table per enum, beside
//! the enum, from which the Python bindings parse a name and messages print it, so a name and
//! its error text exist once.

use thiserror::Error;

/// A settings enum whose values each have one name (`"cholesky"`, `"eye_in_hand"`).
pub trait Named: Copy + PartialEq + 'static {
    /// What the setting is called in messages (`"method"`, `"integrator"`).
    const WHAT: &'static str;
    /// Every value with its name.
    const NAMES: &'static [(&'static str, Self)];

    /// The value named `name`.
    fn from_name(name: &str) -> Result<Self, UnknownName> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, v)| v)
            .ok_or_else(|| UnknownName {
                what: Self::WHAT,
                expected: alternatives(Self::NAMES.iter().map(|(n, _)| *n)),
                got: name.to_owned(),
            })
    }

    /// This value's name.
    fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, v)| *v == self)
            .map_or("", |(n, _)| n)
    }
}

/// A name that is none of a setting's names.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{what} must be {expected}, got '{got}'")]
pub struct UnknownName {
    /// The setting ([`Named::WHAT`]).
    pub what: &'static str,
    /// The names it takes, as a sentence: `'a', 'b' or 'c'`.
    pub expected: String,
    /// The name given.
    pub got: String,
}

/// `'a', 'b' or 'c'`.
fn alternatives<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let quoted: Vec<String> = names.map(|n| format!("'{n}'")).collect();
    match quoted.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.clone(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Colour {
        Red,
        Green,
        Blue,
    }

    impl Named for Colour {
        const WHAT: &'static str = "colour";
        const NAMES: &'static [(&'static str, Self)] = &[
            ("red", Self::Red),
            ("green", Self::Green),
            ("blue", Self::Blue),
        ];
    }

    #[test]
    fn names_parse_print_and_refuse_by_name() {
        for &(name, value) in Colour::NAMES {
            assert_eq!(Colour::from_name(name), Ok(value));
            assert_eq!(value.name(), name);
        }
        let err = Colour::from_name("Red").unwrap_err();
        assert_eq!(
            err.to_string(),
            "colour must be 'red', 'green' or 'blue', got 'Red'"
        );
        assert_eq!(alternatives(["a", "b"].into_iter()), "'a' or 'b'");
        assert_eq!(alternatives(["a"].into_iter()), "'a'");
    }
}
