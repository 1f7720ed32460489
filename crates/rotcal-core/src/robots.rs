//! Built-in robot models.

use crate::error::Result;
use crate::model::dh::DhTable;
use crate::model::Robot;

/// The TOML source of the default arm (`crates/rotcal-core/data/rotcal6.toml`, linked from the
/// repository's `data/rotcal6.toml`).
pub const ROTCAL6_TOML: &str = include_str!("../data/rotcal6.toml");

/// The D-H table of the default arm `rotcal6` (paper Table 1, modified D-H).
#[allow(
    clippy::expect_used,
    reason = "the shipped description is checked by the tests"
)]
pub fn rotcal6_table() -> DhTable {
    DhTable::from_toml_str(ROTCAL6_TOML, "data/rotcal6.toml")
        .expect("the shipped rotcal6 description is valid")
}

/// The default arm `rotcal6`: paper Table 1 (modified D-H) with d1 = 0.400, a1 = 0.150,
/// a2 = 0.450, a3 = 0.035, d4 = 0.420, d6 = 0.080 m; see `data/rotcal6.toml` for limits and
/// inertial parameters.
#[allow(
    clippy::expect_used,
    reason = "the shipped description is checked by the tests"
)]
pub fn rotcal6() -> Robot {
    rotcal6_table()
        .to_robot()
        .expect("the shipped rotcal6 description compiles")
}

/// Looks up a built-in robot by name.
pub fn builtin(name: &str) -> Result<Robot> {
    match name {
        "rotcal6" => Ok(rotcal6()),
        other => Err(crate::CoreError::UnknownName {
            kind: "built-in robot",
            name: other.to_string(),
        }),
    }
}
