//! The paper's figures 4–20 from run folders, plus the loop-latency percentile plot.

use crate::claims::RunFacts;
use crate::plots::{Curve, Panel, draw_figure, draw_percentiles};
use bench::run_folder::Columns;
use controller::ControllerScenario;
use controller::performance::{DecayProfile, PerformanceFunction};
use pair_runtime::process::stats::{ControllerStats, read_json};
use std::path::{Path, PathBuf};

/// Every `STRIDE`-th sample is drawn (2000 points over 40 s at 1 kHz).
const STRIDE: usize = 20;

/// A per-joint signal: joint number (1-based) → one value per logged step.
type JointSignal<'f> = &'f dyn Fn(usize) -> Result<Vec<f64>, String>;

/// One run with what its figures need.
pub struct FigureRun<'a> {
    /// Run folder of the pair.
    pub dir: PathBuf,
    /// Its files.
    pub facts: &'a RunFacts,
    /// Its scenario.
    pub scenario: &'a ControllerScenario,
}

impl FigureRun<'_> {
    fn col(&self, file: &Columns, name: &str) -> Result<Vec<f64>, String> {
        file.column(name)
    }

    fn t(&self) -> Result<Vec<f64>, String> {
        self.col(&self.facts.log, "t_s")
    }

    fn series(&self, t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
        t.iter().zip(v).step_by(STRIDE).map(|(a, b)| (*a, *b)).collect()
    }

    /// Funnel boundaries (upper, lower) of joint `j` for `q` or `x`.
    fn funnel(&self, which: &str, j: usize, t: &[f64]) -> Result<(Vec<f64>, Vec<f64>), String> {
        let stats: ControllerStats = read_json(&self.dir.join("controller_stats.json"))?;
        let delta = stats.delta;
        let branches = if which == "q" { &stats.q_branch_non_negative } else { &stats.x_branch_non_negative };
        let positive = branches.get(j - 1).copied().unwrap_or(true);
        let logged = self.col(&self.facts.log, &format!("alpha_{which}_{j}"))?;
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
    ) -> Result<Vec<Panel>, String> {
        let t = self.t()?;
        let mut panels = Vec::new();
        for j in 1..=6 {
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

    fn q_err(&self, j: usize) -> Result<Vec<f64>, String> {
        self.col(&self.facts.log, &format!("q_err_{j}"))
    }

    fn x(&self, j: usize) -> Result<Vec<f64>, String> {
        self.col(&self.facts.log, &format!("x_{j}"))
    }

    fn tau(&self, j: usize) -> Result<Vec<f64>, String> {
        self.col(&self.facts.log, &format!("tau_{j}"))
    }

    fn omega(&self, j: usize) -> Result<Vec<f64>, String> {
        self.col(&self.facts.log, &format!("omega_{j}"))
    }

    fn qd(&self, j: usize) -> Result<Vec<f64>, String> {
        self.col(&self.facts.telemetry, &format!("qd{j}_radps"))
    }

    /// q̇_r = ξ q̃ + ω − x, from the controller's own log.
    fn qd_ref(&self, j: usize) -> Result<Vec<f64>, String> {
        let xi = self.scenario.controller.xi;
        let (e, w, x) = (self.q_err(j)?, self.omega(j)?, self.x(j)?);
        Ok((0..e.len()).map(|k| xi * e[k] + w[k] - x[k]).collect())
    }

    fn velocity_error(&self, j: usize) -> Result<Vec<f64>, String> {
        let (qd, qr) = (self.qd(j)?, self.qd_ref(j)?);
        Ok(qd.iter().zip(&qr).map(|(a, b)| a - b).collect())
    }

    fn td_error(&self, j: usize) -> Result<Vec<f64>, String> {
        let (w, qd) = (self.omega(j)?, self.qd(j)?);
        Ok(w.iter().zip(&qd).map(|(a, b)| a - b).collect())
    }

    fn q(&self, j: usize) -> Result<Vec<f64>, String> {
        self.col(&self.facts.telemetry, &format!("q{j}_rad"))
    }

    fn q_ref(&self, j: usize) -> Result<Vec<f64>, String> {
        let (q, e) = (self.q(j)?, self.q_err(j)?);
        Ok(q.iter().zip(&e).map(|(a, b)| a - b).collect())
    }

    fn base_panel(&self, names: [&str; 3], labels: [&str; 3], scale: f64) -> Result<Panel, String> {
        let t = self.col(&self.facts.telemetry, "t_s")?;
        let w = self.col(&self.facts.telemetry, "base_qw")?;
        let mut curves = Vec::new();
        for (i, (name, label)) in names.iter().zip(labels).enumerate() {
            let v = self.col(&self.facts.telemetry, name)?;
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
}

/// A figure to draw: file name and what it shows.
pub struct Figure {
    /// PNG file name.
    pub file: String,
    /// Caption.
    pub caption: String,
}

/// Draws the figures of the scenarios present in `runs` into `out`; returns what was drawn.
pub fn draw_all(out: &Path, runs: &[(String, FigureRun)]) -> Result<Vec<Figure>, String> {
    bench::font::load_font().map_err(|e| e.to_string())?;
    let mut drawn = Vec::new();
    let mut fig = |file: &str, caption: &str, y: &str, panels: Vec<Panel>, grid, t_mark| -> Result<(), String> {
        draw_figure(&out.join(file), caption, y, &panels, grid, t_mark)?;
        drawn.push(Figure { file: file.into(), caption: caption.into() });
        Ok(())
    };
    let mut extra = Vec::new();
    let get = |name: &str| runs.iter().find(|(n, _)| n == name).map(|(_, r)| r);
    if let Some(r) = get("s1") {
        let tm = r.t_mark();
        fig(
            "fig04_s1_joint_errors.png",
            "Fig. 4 (S1): joint angle errors q~ with their funnels",
            "q~ (rad)",
            r.joint_panels(&|j| r.q_err(j), "q~", Some("q"), None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig05_s1_velocity_errors.png",
            "Fig. 5 (S1): joint velocity errors",
            "q~' (rad/s)",
            r.joint_panels(&|j| r.velocity_error(j), "q~'", None, None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig06_s1_auxiliary_states.png",
            "Fig. 6 (S1): auxiliary states x with their funnels",
            "x (rad/s)",
            r.joint_panels(&|j| r.x(j), "x", Some("x"), None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig07_s1_torques.png",
            "Fig. 7 (S1): joint control torques",
            "tau (N m)",
            r.joint_panels(&|j| r.tau(j), "tau", None, None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig08_s1_td_errors.png",
            "Fig. 8 (S1): TD velocity estimation errors w - q'",
            "w - q' (rad/s)",
            r.joint_panels(&|j| r.td_error(j), "e_est", None, None)?,
            (3, 2),
            tm,
        )?;
        let att = r.base_panel(["base_qx", "base_qy", "base_qz"], ["roll", "pitch", "yaw"], 2.0)?;
        fig(
            "fig09_s1_base_attitude.png",
            "Fig. 9 (S1): spacecraft base attitude (small-angle rotation vector)",
            "attitude (rad)",
            vec![att],
            (1, 1),
            None,
        )?;
        let tq = r.base_panel(["base_tau_x_nm", "base_tau_y_nm", "base_tau_z_nm"], ["x", "y", "z"], 0.0)?;
        fig(
            "fig10_s1_base_torques.png",
            "Fig. 10 (S1): base attitude torques (PD + disturbance, base frame)",
            "torque (N m)",
            vec![tq],
            (1, 1),
            None,
        )?;
        let timing = Columns::read(&r.dir.join("timing.csv"))?;
        let mut samples = bench::summary::latency_samples(&timing)?;
        let sets: Vec<(&str, Vec<u64>)> = ["round_trip", "compute", "sensor_one_way", "torque_one_way"]
            .into_iter()
            .map(|name| (name, samples.remove(name).unwrap_or_default()))
            .collect();
        draw_percentiles(
            &out.join("latency_percentiles.png"),
            "S1 loop latency percentiles (lockstep run of the report)",
            &sets,
        )?;
        extra.push(Figure {
            file: "latency_percentiles.png".into(),
            caption: "HDR percentile plot of the loop latencies".into(),
        });
    }
    if let Some(r) = get("s2") {
        let tm = r.t_mark();
        fig(
            "fig11_s2_joint_errors.png",
            "Fig. 11 (S2, no base PD, no disturbance): joint angle errors",
            "q~ (rad)",
            r.joint_panels(&|j| r.q_err(j), "q~", Some("q"), None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig12_s2_torques.png",
            "Fig. 12 (S2): joint control torques",
            "tau (N m)",
            r.joint_panels(&|j| r.tau(j), "tau", None, None)?,
            (3, 2),
            tm,
        )?;
    }
    if let Some(r) = get("s3") {
        let tm = r.t_mark();
        fig(
            "fig13_s3_joint_errors.png",
            "Fig. 13 (S3, T = 30 s): joint angle errors",
            "q~ (rad)",
            r.joint_panels(&|j| r.q_err(j), "q~", Some("q"), None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig14_s3_torques.png",
            "Fig. 14 (S3, T = 30 s): joint control torques",
            "tau (N m)",
            r.joint_panels(&|j| r.tau(j), "tau", None, None)?,
            (3, 2),
            tm,
        )?;
    }
    if let Some(r) = get("s4_holdable") {
        let tm = r.t_mark();
        fig(
            "fig15_s4_joint_angles.png",
            "Fig. 15 (S4, alpha^T_x = 0.1): joint angles q and references q_r",
            "q (rad)",
            r.joint_panels(&|j| r.q(j), "q", None, Some(("q_r", &|j| r.q_ref(j))))?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig16_s4_velocities.png",
            "Fig. 16 (S4, alpha^T_x = 0.1): joint velocities q' and references q_r'",
            "q' (rad/s)",
            r.joint_panels(&|j| r.qd(j), "q'", None, Some(("q_r'", &|j| r.qd_ref(j))))?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig17_s4_td.png",
            "Fig. 17 (S4, alpha^T_x = 0.1): joint velocities q' and TD estimates w",
            "rad/s",
            r.joint_panels(&|j| r.qd(j), "q'", None, Some(("w", &|j| r.omega(j))))?,
            (3, 2),
            tm,
        )?;
    }
    if let Some(r) = get("s4") {
        fig(
            "fig15b_s4_as_printed_auxiliary_states.png",
            "S4 as printed (alpha^T_x = 0.01): x leaves its funnel at 1 kHz",
            "x (rad/s)",
            r.joint_panels(&|j| r.x(j), "x", Some("x"), None)?,
            (3, 2),
            r.t_mark(),
        )?;
    }
    if let Some(r) = get("s5") {
        let tm = r.t_mark();
        fig(
            "fig18_s5_joint_errors.png",
            "Fig. 18 (S5, traditional PPC): joint angle errors and the PTPPC's practical bound",
            "q~ (rad)",
            r.joint_panels(&|j| r.q_err(j), "q~", Some("q"), None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig19_s5_velocity_errors.png",
            "Fig. 19 (S5, traditional PPC): joint velocity errors",
            "q~' (rad/s)",
            r.joint_panels(&|j| r.velocity_error(j), "q~'", None, None)?,
            (3, 2),
            tm,
        )?;
        fig(
            "fig20_s5_auxiliary_states.png",
            "Fig. 20 (S5, traditional PPC): auxiliary states x with the exponential funnel",
            "x (rad/s)",
            r.joint_panels(&|j| r.x(j), "x", Some("x"), None)?,
            (3, 2),
            None,
        )?;
    }
    drawn.extend(extra);
    Ok(drawn)
}
