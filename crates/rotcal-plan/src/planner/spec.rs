//! [`PlannerSpec`]: a planner chosen by name with its settings, the one schema that the CLI,
//! the benchmark runner, Python and Rust callers parse into; [`AnyPlanner`], the planner it
//! builds.
//!
//! As a dict or TOML table: `{"planner": "improved_rrt", "step": 0.3, "goal_bias": 0.2}`. The
//! MotionBenchMaker runner's planner ([`PlannerSpec::motionbench`]) is
//! `{"planner": "rrt_connect", "step": 1.0, "vamp_options": true, "pruning": "farthest",
//! "shortcuts": 4, "corner_cut": 0.5}`.
//! Settings not given take the chosen planner's default (RRT, RRT* and RRT-Connect return the
//! raw tree path with goal bias 0.05; the improved RRT uses the paper's configuration). A
//! setting that the chosen planner does not have is an error naming it.

use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::{
    ImprovedRrt, ImprovedRrtSettings, Limits, NearSelection, PlanResult, Planner, Problem, Rrt,
    RrtConnect, RrtConnectSettings, RrtSettings, RrtStar, RrtStarSettings,
};
use crate::error::{PlanError, Result};
use crate::postprocess::{PostProcess, Pruning, Smoothing};
use crate::space::ConfigurationSpace;

/// Most shortcut attempts a spec may ask for (each tests one straight motion).
pub const MAX_SHORTCUTS: usize = 10_000;

/// The planners, by the names files, the CLI and Python use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerKind {
    /// `rrt`: the basic RRT.
    Rrt,
    /// `rrt_star`: RRT* with rewiring.
    RrtStar,
    /// `rrt_connect`: bidirectional RRT-Connect.
    RrtConnect,
    /// `improved_rrt`: the paper's improved RRT.
    ImprovedRrt,
}

impl PlannerKind {
    /// Every kind with its name.
    pub const ALL: [(&'static str, PlannerKind); 4] = [
        ("rrt", Self::Rrt),
        ("rrt_star", Self::RrtStar),
        ("rrt_connect", Self::RrtConnect),
        ("improved_rrt", Self::ImprovedRrt),
    ];
}

impl FromStr for PlannerKind {
    type Err = PlanError;

    fn from_str(name: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, k)| *k)
            .ok_or_else(|| PlanError::InvalidSetting {
                name: "planner",
                message: format!(
                    "unknown planner '{name}' (expected 'rrt', 'rrt_star', 'rrt_connect' or \
                     'improved_rrt')"
                ),
            })
    }
}

/// A planner by name with its extension `step` (state units) and optional settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// Which planner.
    pub planner: PlannerKind,
    /// Extension step (state units).
    pub step: f64,
    /// Probability of sampling the goal (all but RRT-Connect).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_bias: Option<f64>,
    /// Redundant-node pruning of the returned path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pruning: Option<Pruning>,
    /// Cubic B-spline smoothing of the returned path (the paper's interpolating spline).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothing: Option<bool>,
    /// Random shortcut attempts after pruning (0: none; at most [`MAX_SHORTCUTS`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shortcuts: Option<usize>,
    /// Smoothing by a corner-cutting B-spline instead, using up to this fraction (0 to 0.5) of
    /// the shorter adjacent edge per corner: never longer than the pruned path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_cut: Option<f64>,
    /// RRT-Connect: VAMP's options (a straight start-goal try, tree balancing, dynamic-domain
    /// sampling).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vamp_options: Option<bool>,
    /// RRT*: rewiring radius factor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rewire_factor: Option<f64>,
    /// RRT*: return at the first solution instead of refining until the limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_at_first_solution: Option<bool>,
    /// Improved RRT: virtual goal points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub virtual_goal: Option<bool>,
    /// Improved RRT: adaptive step in the safety zone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive_step: Option<bool>,
    /// Improved RRT: radius of the safety zone (state units).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_radius: Option<f64>,
    /// Improved RRT: step growth outside the safety zone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub growth: Option<f64>,
    /// Improved RRT: near-point selection on or off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near_selection: Option<bool>,
    /// Improved RRT: distance gain of the near-point selection.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_gain: Option<f64>,
    /// Improved RRT: environment gain of the near-point selection.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment_gain: Option<f64>,
}

impl PlannerSpec {
    /// `planner` with `step` and every other setting at its default.
    pub fn new(planner: PlannerKind, step: f64) -> Self {
        Self {
            planner,
            step,
            goal_bias: None,
            pruning: None,
            smoothing: None,
            shortcuts: None,
            corner_cut: None,
            vamp_options: None,
            rewire_factor: None,
            stop_at_first_solution: None,
            virtual_goal: None,
            adaptive_step: None,
            safety_radius: None,
            growth: None,
            near_selection: None,
            distance_gain: None,
            environment_gain: None,
        }
    }

    /// Errors on the first setting given that `planner` does not have.
    fn reject(&self, name: &str, settings: &[(&'static str, bool)]) -> Result<()> {
        match settings.iter().find(|(_, given)| *given) {
            Some((setting, _)) => Err(PlanError::InvalidSetting {
                name: setting,
                message: format!("'{setting}' is not a setting of the {name} planner"),
            }),
            None => Ok(()),
        }
    }

    /// The MotionBenchMaker runner's planner with extension step `step`: RRT-Connect with
    /// VAMP's options, farthest-visible pruning, 4 shortcuts and corner cutting at 0.5
    /// (`RrtConnectSettings::vamp(step, PostProcess::shortest())`).
    pub fn motionbench(step: f64) -> Self {
        Self {
            pruning: Some(Pruning::Farthest),
            shortcuts: Some(4),
            corner_cut: Some(0.5),
            vamp_options: Some(true),
            ..Self::new(PlannerKind::RrtConnect, step)
        }
    }

    fn post(&self, mut post: PostProcess) -> Result<PostProcess> {
        if let Some(p) = self.pruning {
            post.pruning = p;
        }
        if let Some(n) = self.shortcuts {
            if n > MAX_SHORTCUTS {
                return Err(PlanError::InvalidSetting {
                    name: "shortcuts",
                    message: format!("at most {MAX_SHORTCUTS}, got {n}"),
                });
            }
            post.shortcuts = n;
        }
        match (self.smoothing, self.corner_cut) {
            (Some(false), Some(_)) => {
                return Err(PlanError::InvalidSetting {
                    name: "corner_cut",
                    message: "'corner_cut' smooths the path; it contradicts 'smoothing': false"
                        .into(),
                })
            }
            (_, Some(fraction)) => {
                if !(fraction > 0.0 && fraction <= 0.5) {
                    return Err(PlanError::InvalidSetting {
                        name: "corner_cut",
                        message: format!("must be in (0, 0.5], got {fraction}"),
                    });
                }
                post.smoothing = Some(Smoothing::corner_cut(fraction));
            }
            (Some(s), None) => post.smoothing = s.then(Smoothing::default),
            (None, None) => {}
        }
        Ok(post)
    }

    /// The planner. Errors on a setting the chosen planner does not have; the planner itself
    /// checks the values when it solves.
    pub fn build(&self) -> Result<AnyPlanner> {
        let star = [
            ("rewire_factor", self.rewire_factor.is_some()),
            (
                "stop_at_first_solution",
                self.stop_at_first_solution.is_some(),
            ),
        ];
        let improved = [
            ("virtual_goal", self.virtual_goal.is_some()),
            ("adaptive_step", self.adaptive_step.is_some()),
            ("safety_radius", self.safety_radius.is_some()),
            ("growth", self.growth.is_some()),
            ("near_selection", self.near_selection.is_some()),
            ("distance_gain", self.distance_gain.is_some()),
            ("environment_gain", self.environment_gain.is_some()),
        ];
        let step = self.step;
        let vamp = [("vamp_options", self.vamp_options.is_some())];
        Ok(match self.planner {
            PlannerKind::Rrt => {
                self.reject("rrt", &star)?;
                self.reject("rrt", &improved)?;
                self.reject("rrt", &vamp)?;
                let mut s = RrtSettings::new(step);
                s.goal_bias = self.goal_bias.unwrap_or(s.goal_bias);
                s.post = self.post(s.post)?;
                AnyPlanner::Rrt(Rrt { settings: s })
            }
            PlannerKind::RrtStar => {
                self.reject("rrt_star", &improved)?;
                self.reject("rrt_star", &vamp)?;
                let mut s = RrtStarSettings::new(step);
                s.goal_bias = self.goal_bias.unwrap_or(s.goal_bias);
                s.rewire_factor = self.rewire_factor.unwrap_or(s.rewire_factor);
                s.stop_at_first_solution = self
                    .stop_at_first_solution
                    .unwrap_or(s.stop_at_first_solution);
                s.post = self.post(s.post)?;
                AnyPlanner::RrtStar(RrtStar { settings: s })
            }
            PlannerKind::RrtConnect => {
                self.reject("rrt_connect", &[("goal_bias", self.goal_bias.is_some())])?;
                self.reject("rrt_connect", &star)?;
                self.reject("rrt_connect", &improved)?;
                let mut s = match self.vamp_options {
                    Some(true) => RrtConnectSettings::vamp(step, PostProcess::NONE),
                    _ => RrtConnectSettings::new(step),
                };
                s.post = self.post(s.post)?;
                AnyPlanner::RrtConnect(RrtConnect { settings: s })
            }
            PlannerKind::ImprovedRrt => {
                self.reject("improved_rrt", &star)?;
                self.reject("improved_rrt", &vamp)?;
                let mut s = ImprovedRrtSettings::paper(step);
                s.goal_bias = self.goal_bias.unwrap_or(s.goal_bias);
                s.virtual_goal = self.virtual_goal.unwrap_or(s.virtual_goal);
                s.adaptive_step = self.adaptive_step.unwrap_or(s.adaptive_step);
                s.safety_radius = self.safety_radius.unwrap_or(s.safety_radius);
                s.growth = self.growth.unwrap_or(s.growth);
                if self.near_selection == Some(false) {
                    s.near_selection = None;
                }
                if let Some(ns) = s.near_selection.as_mut() {
                    *ns = NearSelection {
                        distance_gain: self.distance_gain.unwrap_or(ns.distance_gain),
                        environment_gain: self.environment_gain.unwrap_or(ns.environment_gain),
                        ..*ns
                    };
                }
                s.post = self.post(s.post)?;
                AnyPlanner::Improved(ImprovedRrt { settings: s })
            }
        })
    }
}

/// One of the planners of this crate, chosen at run time (built by [`PlannerSpec::build`], or
/// directly from a planner's settings).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyPlanner {
    /// RRT.
    Rrt(Rrt),
    /// RRT*.
    RrtStar(RrtStar),
    /// RRT-Connect.
    RrtConnect(RrtConnect),
    /// The improved RRT.
    Improved(ImprovedRrt),
}

impl<const N: usize> Planner<N> for AnyPlanner {
    fn name(&self) -> &'static str {
        match self {
            Self::Rrt(p) => Planner::<N>::name(p),
            Self::RrtStar(p) => Planner::<N>::name(p),
            Self::RrtConnect(p) => Planner::<N>::name(p),
            Self::Improved(p) => Planner::<N>::name(p),
        }
    }

    fn solve<S: ConfigurationSpace<N>>(
        &self,
        space: &S,
        problem: &Problem<N>,
        limits: &Limits,
        seed: u64,
    ) -> Result<PlanResult<N>> {
        match self {
            Self::Rrt(p) => p.solve(space, problem, limits, seed),
            Self::RrtStar(p) => p.solve(space, problem, limits, seed),
            Self::RrtConnect(p) => p.solve(space, problem, limits, seed),
            Self::Improved(p) => p.solve(space, problem, limits, seed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_settings_are_checked_per_planner() {
        for (name, kind) in PlannerKind::ALL {
            assert_eq!(name.parse::<PlannerKind>().unwrap(), kind);
        }
        assert!("rrtstar".parse::<PlannerKind>().is_err());
        let mut spec = PlannerSpec::new(PlannerKind::RrtConnect, 0.2);
        spec.goal_bias = Some(0.1);
        let e = spec.build().unwrap_err().to_string();
        assert!(e.contains("goal_bias") && e.contains("rrt_connect"), "{e}");
        let mut spec = PlannerSpec::new(PlannerKind::ImprovedRrt, 0.3);
        spec.near_selection = Some(false);
        spec.pruning = Some(Pruning::Forward);
        let AnyPlanner::Improved(p) = spec.build().unwrap() else {
            panic!("expected the improved RRT");
        };
        assert!(p.settings.near_selection.is_none());
        assert_eq!(p.settings.post.pruning, Pruning::Forward);
    }

    #[test]
    fn the_motionbench_spec_is_the_runners_planner() {
        let from_json: PlannerSpec = serde_json::from_str(
            r#"{"planner": "rrt_connect", "step": 1.0, "vamp_options": true,
                "pruning": "farthest", "shortcuts": 4, "corner_cut": 0.5}"#,
        )
        .unwrap();
        assert_eq!(from_json, PlannerSpec::motionbench(1.0));
        let runner = AnyPlanner::RrtConnect(RrtConnect {
            settings: RrtConnectSettings::vamp(1.0, PostProcess::shortest()),
        });
        assert_eq!(from_json.build().unwrap(), runner);
        let mut spec = PlannerSpec::motionbench(1.0);
        spec.smoothing = Some(false);
        let e = spec.build().unwrap_err().to_string();
        assert!(e.contains("corner_cut") && e.contains("smoothing"), "{e}");
        spec.smoothing = None;
        spec.shortcuts = Some(MAX_SHORTCUTS + 1);
        let e = spec.build().unwrap_err().to_string();
        assert!(e.contains("shortcuts"), "{e}");
        for bad in [0.0, 0.7, f64::NAN, -0.1] {
            let mut spec = PlannerSpec::motionbench(1.0);
            spec.corner_cut = Some(bad);
            let e = spec.build().unwrap_err().to_string();
            assert!(e.contains("corner_cut"), "{bad}: {e}");
        }
        let mut spec = PlannerSpec::new(PlannerKind::RrtStar, 0.5);
        spec.vamp_options = Some(true);
        let e = spec.build().unwrap_err().to_string();
        assert!(e.contains("vamp_options") && e.contains("rrt_star"), "{e}");
    }

    #[test]
    fn toml_and_rust_give_the_same_planner() {
        let from_toml: PlannerSpec =
            toml::from_str("planner = \"rrt_star\"\nstep = 0.5\nrewire_factor = 2.0\n").unwrap();
        let mut from_rust = PlannerSpec::new(PlannerKind::RrtStar, 0.5);
        from_rust.rewire_factor = Some(2.0);
        assert_eq!(from_toml, from_rust);
        assert_eq!(from_toml.build().unwrap(), from_rust.build().unwrap());
        assert!(
            toml::from_str::<PlannerSpec>("planner = \"rrt\"\nstep = 0.5\nstpe = 1.0").is_err()
        );
    }
}
