//! `rotcal reproduce`: runs the paper's experiments in simulation on the built-in rotcal6 arm
//! and writes a report directory (`report.md` plus machine-readable results).
//!
//! Each section is one module; a progress bar on stderr (hidden off a terminal and under
//! `CI=true`) counts them.

mod alignment;
mod arm_path;
mod calibration;
mod figures;
mod identification;
mod kinematics;
mod planner_figures;
pub mod planning;
mod pointcloud;
mod registration;
mod tracking;

use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::cli::staging::Staged;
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

/// Runs every available experiment and writes the report; returns the report path.
///
/// The report is written into a temporary sibling folder and renamed into place when every
/// section has succeeded (`--force` replaces the old folder as a whole); a failed or
/// interrupted run leaves the old output as it was.
pub fn run(options: &ReproduceOptions) -> Result<PathBuf, String> {
    let staged = Staged::dir(&options.out, options.force)?;
    let staged_options = ReproduceOptions {
        out: staged.path().to_path_buf(),
        ..options.clone()
    };
    write_report(&staged_options)?;
    Ok(staged.commit()?.join("report.md"))
}

/// The report's files, written into `options.out`.
fn write_report(options: &ReproduceOptions) -> Result<(), String> {
    let mut log = McapLog::create(&options.out.join("rotcal.mcap"))?;
    fn context(name: &'static str) -> impl FnOnce(String) -> String {
        move |e| format!("{name} section: {e}")
    }
    type Run<'a> = Box<dyn FnOnce(&mut McapLog) -> Result<Section, String> + 'a>;
    let steps: Vec<(&'static str, Run)> = vec![
        ("kinematics", Box::new(|_| kinematics::run(options))),
        ("Table 7", Box::new(|log| tracking::run(options, log))),
        ("nine-point", Box::new(|_| calibration::run(options))),
        ("identification", Box::new(|_| identification::run(options))),
        ("Tables 2-4", Box::new(|_| pointcloud::run(options))),
        (
            "registration figure",
            Box::new(|log| registration::run(options, log)),
        ),
        ("Tables 5 and 6", Box::new(|_| planning::run(options))),
        (
            "Figures 7 and 8",
            Box::new(|_| planner_figures::run(options)),
        ),
        ("arm path", Box::new(|log| arm_path::run(options, log))),
        ("Tables 8 and 9", Box::new(|_| alignment::run(options))),
    ];
    let bar = progress_bar(steps.len() as u64);
    let mut sections = Vec::with_capacity(steps.len());
    for (name, step) in steps {
        bar.set_message(name);
        sections.push(step(&mut log).map_err(context(name))?);
        bar.inc(1);
    }
    bar.finish_and_clear();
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
        "## Log\n\n`rotcal.mcap` opens in Foxglove (File > Open local file; JSON messages with Foxglove's published schemas; times are the wall clock of the run):\n\n\
         | topic | schema | what |\n|---|---|---|\n\
         | `/tf` | foxglove.FrameTransforms | link poses: the CTC run of Table 7 (0–4.5 s), then the planned move between workstations (from {start} s); the depth camera |\n\
         | `/scene` | foxglove.SceneUpdate | the robot's shapes (visual, else collision; meshes as triangle lists), attached to the link frames |\n\
         | `/arm_path/scene` | foxglove.SceneUpdate | the three-workstation cell and the planned TCP path (line strip) |\n\
         | `/pointcloud/scene` | foxglove.PointCloud | the depth scene of the registration figure, frame `depth_camera` |\n\
         | `/pointcloud/template` | foxglove.PointCloud | the template at the estimated pose, frame `depth_camera` |\n\
         | `/joint_states/desired`, `/joint_states/ctc`, `/joint_states/pid` | foxglove.JointStates | Table 7 run, 100 Hz |\n\
         | `/joint_states/planned` | foxglove.JointStates | the planned move, 50 Hz |\n",
        start = arm_path::START_TIME
    );
    let path = options.out.join("report.md");
    std::fs::write(&path, report).map_err(|e| format!("{}: {e}", path.display()))
}

/// A progress bar on stderr, hidden when stderr is not a terminal or `CI` is set to `true`
/// (so that test and CI logs stay clean).
fn progress_bar(len: u64) -> ProgressBar {
    let ci = std::env::var("CI").is_ok_and(|v| v.eq_ignore_ascii_case("true"));
    let target = if ci || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    if let Ok(style) =
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}")
    {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}
