//! `rotcal reproduce`: runs the paper's experiments in simulation on the built-in rotcal6 arm
//! and writes a report directory (`report.md` plus machine-readable results).
//!
//! Each section is one module; sections not built yet are listed in the report as pending,
//! with the issue that will add them.

mod alignment;
mod calibration;
mod figures;
mod kinematics;
pub mod planning;
mod pointcloud;
mod tracking;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::mcap_log::McapLog;

/// Settings of a reproduction run.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Trials per randomised experiment (`None`: each experiment's default).
    pub trials: Option<usize>,
    /// Seed of every random draw.
    pub seed: u64,
    /// A short run (well under a minute).
    pub quick: bool,
    /// Overwrite an existing, non-empty output directory.
    pub force: bool,
}

/// One report section: markdown text and a JSON document.
pub(crate) struct Section {
    /// File stem of the JSON document.
    pub name: &'static str,
    /// Markdown for report.md.
    pub markdown: String,
    /// Machine-readable results.
    pub json: serde_json::Value,
}

/// Paper tables not reproduced yet, with the issue that adds them.
const PENDING: &[(&str, &str)] = &[(
    "Figures 7, 8 and 13 and the point-cloud figures",
    "issues 4 and 5",
)];

/// Runs every available experiment and writes the report; returns the report path.
pub fn run(options: &ReproduceOptions) -> Result<PathBuf, String> {
    prepare_output(&options.out, options.force)?;
    let mut log = McapLog::create(&options.out.join("rotcal.mcap"))?;
    fn context(name: &'static str) -> impl Fn(String) -> String {
        move |e| format!("{name} section: {e}")
    }
    let sections = vec![
        kinematics::run(options).map_err(context("kinematics"))?,
        tracking::run(options, &mut log).map_err(context("Table 7"))?,
        calibration::run(options).map_err(context("nine-point"))?,
        pointcloud::run(options).map_err(context("Tables 2-4"))?,
        planning::run(options).map_err(context("Tables 5 and 6"))?,
        alignment::run(options).map_err(context("Tables 8 and 9"))?,
    ];
    log.finish()?;
    let mut report = String::new();
    let _ = writeln!(report, "# rotcal reproduction report\n");
    let _ = writeln!(
        report,
        "Paper: *Research on automated calibration technology for manual position of moment-aware rotary machinery* \
         (Jia & Kang). Robot: the built-in `rotcal6` (paper Table 1, modified D-H). Seed {}, {} run.\n",
        options.seed,
        if options.quick { "quick" } else { "full" }
    );
    for s in &sections {
        report.push_str(&s.markdown);
        report.push('\n');
        let path = options.out.join(format!("{}.json", s.name));
        let text = serde_json::to_string_pretty(&s.json).map_err(|e| e.to_string())?;
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let _ = writeln!(
        report,
        "## Log\n\n`rotcal.mcap` opens in Foxglove (File > Open local file): `/tf` carries the link poses \
         (foxglove.FrameTransform), `/scene` the robot's collision shapes (foxglove.SceneUpdate, attached to \
         the link frames), `/joint_states/*` the desired, CTC and PID joint states (rotcal.JointState, JSON).\n"
    );
    let _ = writeln!(report, "## Not reproduced yet\n");
    for (what, issue) in PENDING {
        let _ = writeln!(report, "- {what}: {issue}");
    }
    let path = options.out.join("report.md");
    std::fs::write(&path, report).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// Creates the output directory; an existing non-empty one needs `force`.
fn prepare_output(out: &Path, force: bool) -> Result<(), String> {
    if out.exists() {
        let non_empty = std::fs::read_dir(out)
            .map_err(|e| format!("{}: {e}", out.display()))?
            .next()
            .is_some();
        if non_empty && !force {
            return Err(format!(
                "{} exists and is not empty (use --force to overwrite)",
                out.display()
            ));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))
}
