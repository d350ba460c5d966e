//! The paper's figures 4–20 from run folders, plus the arm's pose over S1 and the loop-latency
//! percentile plot.

use crate::arm_pose::{draw_arm_poses, snapshots};
use crate::claims::RunFacts;
use crate::plots::{Curve, DrawError, Panel, draw_figure, draw_percentiles};
use bench::font::FontError;
use bench::run_folder::{Columns, NoColumnError, ReadColumnsError};
use controller::ControllerScenario;
use controller::performance::{DecayProfile, PerformanceFunction};
use ipc_types::JOINT_COUNT;
use pair_runtime::process::stats::{ControllerStats, StatsReadError, read_json};
use plant::model::ArmModel;
use std::path::{Path, PathBuf};

/// Every `STRIDE`-th sample is drawn (2000 points over 40 s at 1 kHz).
const STRIDE: usize = 20;

/// Rows × columns of a joint figure's panels, one per joint.
const JOINT_GRID: (usize, usize) = (3, 2);
const _: () = assert!(JOINT_GRID.0 * JOINT_GRID.1 == JOINT_COUNT, "one panel per joint");

/// A per-joint signal: joint number (1-based) → one value per logged step.
type JointSignal<'f> = &'f dyn Fn(usize) -> Result<Vec<f64>, NoColumnError>;

/// Why the figures could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The font the figures' text is drawn with is missing or unusable.
    #[error(transparent)]
    Font(#[from] FontError),
    /// A record lacks a column a figure draws.
    #[error(transparent)]
    Column(#[from] NoColumnError),
    /// `controller_stats.json` (δ and the funnels' branches) is missing or unfinished.
    #[error(transparent)]
    Stats(#[from] StatsReadError),
    /// `timing.csv`, which the latency plot is made from, is missing or unreadable.
    #[error(transparent)]
    Timing(#[from] ReadColumnsError),
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Draw(#[from] DrawError),
}

/// One run with what its figures need.
pub struct FigureRun<'a> {
    /// Run folder of the pair.
    pub dir: PathBuf,
    /// Its files.
    pub facts: &'a RunFacts,
    /// Its scenario.
    pub scenario: &'a ControllerScenario,
    /// The arm its plant simulated (for the pose figure).
    pub model: &'a ArmModel<JOINT_COUNT>,
}

impl FigureRun<'_> {
    fn t(&self) -> Result<Vec<f64>, NoColumnError> {
        self.facts.log.column("t_s")
    }

    fn series(&self, t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
        t.iter().zip(v).step_by(STRIDE).map(|(a, b)| (*a, *b)).collect()
    }

    /// Funnel boundaries (upper, lower) of joint `j` for `q` or `x`.
    fn funnel(&self, which: &str, j: usize, t: &[f64]) -> Result<(Vec<f64>, Vec<f64>), FigureError> {
        let stats: ControllerStats = read_json(&self.dir.join("controller_stats.json"))?;
        let delta = stats.delta;
        let branches = if which == "q" { &stats.q_branch_non_negative } else { &stats.x_branch_non_negative };
        let positive = branches.get(j - 1).copied().unwrap_or(true);
        let logged = self.facts.log.column(&format!("alpha_{which}_{j}"))?;
        let c = &self.scenario.controller;
        let practical = PerformanceFunction {
            profile: DecayProfile::PrescribedTime { settling_time_s: c.settling_time_s, gamma: c.gamma },
            initial: c.funnel_q.initial.0[j - 1],
            steady: c.funnel_q.steady.0[j - 1],
        };
        let alpha: Vec<f64> =
            logged.iter().zip(t).map(|(a, t)| if a.is_finite() { *a } else { practical.value(*t) }).collect();
        let (up, lo) = if positive { (1.0, -delta) } else { (delta, -1.0) };
        Ok((alpha.iter().map(|a| up * a).collect(), alpha.iter().map(|a| lo * a).collect()))
    }

    /// Six panels of `value(j)` with optional funnel boundaries.
    fn joint_panels(
        &self,
        value: JointSignal,
        label: &str,
        funnel: Option<&str>,
        extra: Option<(&str, JointSignal)>,
    ) -> Result<Vec<Panel>, FigureError> {
        let t = self.t()?;
        let mut panels = Vec::new();
        for j in 1..=JOINT_COUNT {
            let mut curves = vec![Curve {
                label: format!("{label}{j}"),
                points: self.series(&t, &value(j)?),
                dashed: false,
                colour: 0,
            }];
            if let Some((extra_label, extra_value)) = extra {
                curves.push(Curve {
                    label: format!("{extra_label}{j}"),
                    points: self.series(&t, &extra_value(j)?),
                    dashed: true,
                    colour: 2,
                });
            }
            if let Some(which) = funnel {
                let (up, lo) = self.funnel(which, j, &t)?;
                curves.push(Curve {
                    label: "funnel, upper".into(),
                    points: self.series(&t, &up),
                    dashed: true,
                    colour: 1,
                });
                curves.push(Curve {
                    label: "funnel, lower".into(),
                    points: self.series(&t, &lo),
                    dashed: true,
                    colour: 3,
                });
            }
            panels.push(Panel { title: format!("joint {j}"), curves });
        }
        Ok(panels)
    }

    fn q_err(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        self.facts.log.column(&format!("q_err_{j}"))
    }

    fn x(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        self.facts.log.column(&format!("x_{j}"))
    }

    fn tau(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        self.facts.log.column(&format!("tau_{j}"))
    }

    fn omega(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        self.facts.log.column(&format!("omega_{j}"))
    }

    fn qd(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        self.facts.telemetry.column(&format!("qd{j}_radps"))
    }

    /// q̇_r = ξ q̃ + ω − x, from the controller's own log.
    fn qd_ref(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        let xi = self.scenario.controller.xi;
        let (e, w, x) = (self.q_err(j)?, self.omega(j)?, self.x(j)?);
        Ok((0..e.len()).map(|k| xi * e[k] + w[k] - x[k]).collect())
    }

    fn velocity_error(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        let (qd, qr) = (self.qd(j)?, self.qd_ref(j)?);
        Ok(qd.iter().zip(&qr).map(|(a, b)| a - b).collect())
    }

    fn td_error(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        let (w, qd) = (self.omega(j)?, self.qd(j)?);
        Ok(w.iter().zip(&qd).map(|(a, b)| a - b).collect())
    }

    fn q(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        self.facts.telemetry.column(&format!("q{j}_rad"))
    }

    fn q_ref(&self, j: usize) -> Result<Vec<f64>, NoColumnError> {
        let (q, e) = (self.q(j)?, self.q_err(j)?);
        Ok(q.iter().zip(&e).map(|(a, b)| a - b).collect())
    }

    fn base_panel(&self, names: [&str; 3], labels: [&str; 3], scale: f64) -> Result<Panel, NoColumnError> {
        let t = self.facts.telemetry.column("t_s")?;
        let w = self.facts.telemetry.column("base_qw")?;
        let mut curves = Vec::new();
        for (i, (name, label)) in names.iter().zip(labels).enumerate() {
            let v = self.facts.telemetry.column(name)?;
            // Attitude: small-angle rotation vector 2·sgn(w)·(x, y, z) of the base quaternion.
            let v: Vec<f64> =
                if scale == 0.0 { v } else { v.iter().zip(&w).map(|(a, w)| scale * w.signum() * a).collect() };
            curves.push(Curve { label: label.into(), points: self.series(&t, &v), dashed: false, colour: i });
        }
        Ok(Panel { title: String::new(), curves })
    }

    fn t_mark(&self) -> Option<f64> {
        Some(self.scenario.controller.settling_time_s)
    }

    /// The six panels of what `shows` names.
    fn shown_panels(&self, shows: Shows) -> Result<Vec<Panel>, FigureError> {
        match shows {
            Shows::JointErrors => self.joint_panels(&|j| self.q_err(j), "q~", Some("q"), None),
            Shows::VelocityErrors => self.joint_panels(&|j| self.velocity_error(j), "q~'", None, None),
            Shows::AuxiliaryStates => self.joint_panels(&|j| self.x(j), "x", Some("x"), None),
            Shows::Torques => self.joint_panels(&|j| self.tau(j), "tau", None, None),
            Shows::TdErrors => self.joint_panels(&|j| self.td_error(j), "e_est", None, None),
            Shows::AnglesAndReferences => {
                self.joint_panels(&|j| self.q(j), "q", None, Some(("q_r", &|j| self.q_ref(j))))
            }
            Shows::VelocitiesAndReferences => {
                self.joint_panels(&|j| self.qd(j), "q'", None, Some(("q_r'", &|j| self.qd_ref(j))))
            }
            Shows::VelocitiesAndTd => self.joint_panels(&|j| self.qd(j), "q'", None, Some(("w", &|j| self.omega(j)))),
        }
    }

    /// Draws `figure` of this run into `out`.
    fn draw_joint_figure(&self, out: &Path, figure: &JointFigure) -> Result<Figure, FigureError> {
        let panels = self.shown_panels(figure.shows)?;
        let t_mark = if figure.t_mark { self.t_mark() } else { None };
        draw(out, (figure.file, figure.caption), figure.shows.y_label(), &panels, JOINT_GRID, t_mark)
    }

    /// Figs 9 and 10: the base's attitude and the torques on it.
    fn draw_base_figures(&self, out: &Path) -> Result<[Figure; 2], FigureError> {
        let attitude = self.base_panel(["base_qx", "base_qy", "base_qz"], ["roll", "pitch", "yaw"], 2.0)?;
        let torques = self.base_panel(["base_tau_x_nm", "base_tau_y_nm", "base_tau_z_nm"], ["x", "y", "z"], 0.0)?;
        let names = [
            ("fig09_s1_base_attitude.png", "Fig. 9 (S1): spacecraft base attitude (small-angle rotation vector)"),
            ("fig10_s1_base_torques.png", "Fig. 10 (S1): base attitude torques (PD + disturbance, base frame)"),
        ];
        Ok([
            draw(out, names[0], "attitude (rad)", &[attitude], (1, 1), None)?,
            draw(out, names[1], "torque (N m)", &[torques], (1, 1), None)?,
        ])
    }

    /// The arm's pose at the start, on its way in before the prescribed time T, and at the end, from the plant's
    /// kinematics of `telemetry.csv`'s states.
    fn draw_arm_poses(&self, out: &Path) -> Result<Figure, FigureError> {
        let t = self.t()?;
        let end = t.last().copied().unwrap_or(0.0);
        let prescribed = self.t_mark().unwrap_or(end / 2.0);
        let instants = [0.0, prescribed / 20.0, prescribed / 8.0, prescribed / 4.0, prescribed / 2.0, end];
        let shots = snapshots(&self.facts.telemetry, &instants)?;
        let file = "arm_pose_s1.png";
        let caption = "S1: the arm and its base at six instants, from the plant's kinematics";
        draw_arm_poses(&out.join(file), caption, self.model, &shots)?;
        Ok(Figure { file: file.into(), caption: caption.into() })
    }

    /// The HDR percentile plot of this run's loop latencies.
    fn draw_latency(&self, out: &Path) -> Result<Figure, FigureError> {
        let timing = Columns::read(&self.dir.join("timing.csv"))?;
        let mut samples = bench::summary::latency_samples(&timing)?;
        let sets: Vec<(&str, Vec<u64>)> = ["round_trip", "compute", "sensor_one_way", "torque_one_way"]
            .into_iter()
            .map(|name| (name, samples.remove(name).unwrap_or_default()))
            .collect();
        let file = "latency_percentiles.png";
        draw_percentiles(&out.join(file), "S1 loop latency percentiles (lockstep run of the report)", &sets)?;
        Ok(Figure { file: file.into(), caption: "HDR percentile plot of the loop latencies".into() })
    }
}

/// A figure to draw: file name and what it shows.
pub struct Figure {
    /// PNG file name.
    pub file: String,
    /// Caption.
    pub caption: String,
}

/// What the six joint panels of a figure show: one signal, with its funnel or a second signal
/// (dashed) beside it.
#[derive(Debug, Clone, Copy)]
enum Shows {
    /// q̃, with the q funnel.
    JointErrors,
    /// q̇ − q̇_r.
    VelocityErrors,
    /// x, with the x funnel.
    AuxiliaryStates,
    /// τ.
    Torques,
    /// ω − q̇, the TD's estimation error.
    TdErrors,
    /// q, with q_r.
    AnglesAndReferences,
    /// q̇, with q̇_r.
    VelocitiesAndReferences,
    /// q̇, with the TD's estimate ω.
    VelocitiesAndTd,
}

impl Shows {
    /// The y axis label of its panels.
    fn y_label(self) -> &'static str {
        match self {
            Shows::JointErrors => "q~ (rad)",
            Shows::VelocityErrors => "q~' (rad/s)",
            Shows::AuxiliaryStates => "x (rad/s)",
            Shows::Torques => "tau (N m)",
            Shows::TdErrors => "w - q' (rad/s)",
            Shows::AnglesAndReferences => "q (rad)",
            Shows::VelocitiesAndReferences => "q' (rad/s)",
            Shows::VelocitiesAndTd => "rad/s",
        }
    }
}

/// A figure of six joint panels, one per joint.
struct JointFigure {
    /// PNG file name.
    file: &'static str,
    /// Caption, drawn as its title.
    caption: &'static str,
    /// What its panels show.
    shows: Shows,
    /// Whether the prescribed time T is marked.
    t_mark: bool,
}

/// A joint figure with T marked.
const fn marked(file: &'static str, caption: &'static str, shows: Shows) -> JointFigure {
    JointFigure { file, caption, shows, t_mark: true }
}

/// The joint figures of each scenario, in report order. Fig. 20 has no T: the traditional PPC's
/// exponential funnel prescribes none.
const JOINT_FIGURES: [(&str, &[JointFigure]); 6] = [
    (
        "s1",
        &[
            marked(
                "fig04_s1_joint_errors.png",
                "Fig. 4 (S1): joint angle errors q~ with their funnels",
                Shows::JointErrors,
            ),
            marked("fig05_s1_velocity_errors.png", "Fig. 5 (S1): joint velocity errors", Shows::VelocityErrors),
            marked(
                "fig06_s1_auxiliary_states.png",
                "Fig. 6 (S1): auxiliary states x with their funnels",
                Shows::AuxiliaryStates,
            ),
            marked("fig07_s1_torques.png", "Fig. 7 (S1): joint control torques", Shows::Torques),
            marked("fig08_s1_td_errors.png", "Fig. 8 (S1): TD velocity estimation errors w - q'", Shows::TdErrors),
        ],
    ),
    (
        "s2",
        &[
            marked(
                "fig11_s2_joint_errors.png",
                "Fig. 11 (S2, no base PD, no disturbance): joint angle errors",
                Shows::JointErrors,
            ),
            marked("fig12_s2_torques.png", "Fig. 12 (S2): joint control torques", Shows::Torques),
        ],
    ),
    (
        "s3",
        &[
            marked("fig13_s3_joint_errors.png", "Fig. 13 (S3, T = 30 s): joint angle errors", Shows::JointErrors),
            marked("fig14_s3_torques.png", "Fig. 14 (S3, T = 30 s): joint control torques", Shows::Torques),
        ],
    ),
    (
        "s4_holdable",
        &[
            marked(
                "fig15_s4_joint_angles.png",
                "Fig. 15 (S4, alpha^T_x = 0.1): joint angles q and references q_r",
                Shows::AnglesAndReferences,
            ),
            marked(
                "fig16_s4_velocities.png",
                "Fig. 16 (S4, alpha^T_x = 0.1): joint velocities q' and references q_r'",
                Shows::VelocitiesAndReferences,
            ),
            marked(
                "fig17_s4_td.png",
                "Fig. 17 (S4, alpha^T_x = 0.1): joint velocities q' and TD estimates w",
                Shows::VelocitiesAndTd,
            ),
        ],
    ),
    (
        "s4",
        &[marked(
            "fig15b_s4_as_printed_auxiliary_states.png",
            "S4 as printed (alpha^T_x = 0.01): x leaves its funnel at 1 kHz",
            Shows::AuxiliaryStates,
        )],
    ),
    (
        "s5",
        &[
            marked(
                "fig18_s5_joint_errors.png",
                "Fig. 18 (S5, traditional PPC): joint angle errors and the PTPPC's practical bound",
                Shows::JointErrors,
            ),
            marked(
                "fig19_s5_velocity_errors.png",
                "Fig. 19 (S5, traditional PPC): joint velocity errors",
                Shows::VelocityErrors,
            ),
            JointFigure {
                file: "fig20_s5_auxiliary_states.png",
                caption: "Fig. 20 (S5, traditional PPC): auxiliary states x with the exponential funnel",
                shows: Shows::AuxiliaryStates,
                t_mark: false,
            },
        ],
    ),
];

/// Draws `panels` into `out` as the figure `(file, caption)`.
fn draw(
    out: &Path,
    (file, caption): (&str, &str),
    y_label: &str,
    panels: &[Panel],
    grid: (usize, usize),
    t_mark: Option<f64>,
) -> Result<Figure, FigureError> {
    draw_figure(&out.join(file), caption, y_label, panels, grid, t_mark)?;
    Ok(Figure { file: file.into(), caption: caption.into() })
}

/// Draws the figures of the scenarios present in `runs` into `out`; returns what was drawn.
pub fn draw_all(out: &Path, runs: &[(String, FigureRun)]) -> Result<Vec<Figure>, FigureError> {
    bench::font::load_font()?;
    let get = |name: &str| runs.iter().find(|(n, _)| n == name).map(|(_, r)| r);
    let mut drawn = Vec::new();
    for (scenario, figures) in JOINT_FIGURES {
        let Some(run) = get(scenario) else { continue };
        for figure in figures {
            drawn.push(run.draw_joint_figure(out, figure)?);
        }
        if scenario == "s1" {
            drawn.extend(run.draw_base_figures(out)?);
        }
    }
    // The pose and latency plots are not the paper's: they come last.
    if let Some(s1) = get("s1") {
        drawn.push(s1.draw_arm_poses(out)?);
        drawn.push(s1.draw_latency(out)?);
    }
    Ok(drawn)
}
