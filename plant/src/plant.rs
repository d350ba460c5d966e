//! The simulated plant: model + environment + integrator, stepped once per control period.

use crate::config::PlantConfig;
use crate::dynamics::{self, Momentum};
use crate::environment::{BaseAttitudePd, Disturbance};
use crate::error::{PlantConfigError, PlantSetStateError, PlantStepError};
use crate::integrator::{StageEvaluation, rk4_step};
use crate::math::kernel::{SV, V3, joint_array, joint_vector};
use crate::math::{JointVector, UnitQuaternion, Vector3, Vector6};
use crate::model::{ArmModel, BaseKind};
use crate::state::{GeneralizedForce, State};
use crate::telemetry::TelemetryRecord;

/// A free-floating (or fixed-base) arm with its environment, advanced one control period at a time.
///
/// ```
/// use plant::{Plant, config::PlantConfig, model::ArmModel};
/// let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
/// let config = PlantConfig::default();
/// let model: ArmModel<6> = config.load_model(root)?;
/// let mut plant = Plant::new(model, &config)?;
/// let h = 1e-3;
/// for k in 0..10 {
///     let record = plant.step(&[1.0; 6], k as f64 * h, h)?;
///     assert_eq!(record.t, k as f64 * h);
/// }
/// assert!(plant.joint_angles()[0] > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Plant<const N: usize> {
    model: ArmModel<N>,
    substeps: u32,
    pd: Option<BaseAttitudePd>,
    disturbance: Option<Disturbance<N>>,
    state: State<N>,
    attitude_reference: UnitQuaternion,
}

impl<const N: usize> Plant<N> {
    /// A plant at rest (base at the world origin, axes aligned, joints at `config.initial_q_rad`,
    /// zero by default) after validating `config`.
    ///
    /// Takes from `config` the sub-steps, the PD loop and its gains, the disturbance and gravity;
    /// `config.model` is not read here (see [`PlantConfig::load_model`]).
    pub fn new(model: ArmModel<N>, config: &PlantConfig) -> Result<Self, PlantConfigError> {
        config.validate()?;
        let model = model.with_gravity(Vector3::from(config.gravity_mps2));
        let mut state = State::default();
        match config.initial_q_rad.len() {
            0 => {}
            n if n == N => state.q = JointVector::from_fn(|i, _| config.initial_q_rad[i]),
            n => return Err(PlantConfigError::InitialAnglesLength { given: n, joints: N }),
        }
        Ok(Self {
            model,
            substeps: config.substeps,
            pd: config
                .base_attitude_pd
                .then_some(BaseAttitudePd { kp: config.base_kp_nm_per_rad, kd: config.base_kd_nms_per_rad }),
            disturbance: config
                .disturbance
                .then(|| Disturbance::new(config.disturbance_amplitude_nm, config.disturbance_frequency_hz)),
            state,
            attitude_reference: UnitQuaternion::identity(),
        })
    }

    /// Replaces the state; the attitude PD (if on) then holds this state's base orientation.
    ///
    /// The orientation is renormalised (a quaternion built with `new_unchecked` may be off unit length);
    /// a zero quaternion counts as not finite.
    pub fn set_state(&mut self, mut state: State<N>) -> Result<(), PlantSetStateError> {
        state.base_orientation = UnitQuaternion::new_normalize(state.base_orientation.into_inner());
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        for (field, ok) in [
            ("base_position", finite(state.base_position.as_slice())),
            ("base_orientation", finite(state.base_orientation.coords.as_slice())),
            ("base_velocity", finite(state.base_velocity.as_slice())),
            ("q", finite(state.q.as_slice())),
            ("qd", finite(state.qd.as_slice())),
        ] {
            if !ok {
                return Err(PlantSetStateError::NotFinite { field });
            }
        }
        if self.model.base_kind() == BaseKind::Fixed && state.base_velocity != Vector6::zeros() {
            return Err(PlantSetStateError::FixedBaseMoving { norm: state.base_velocity.norm() });
        }
        self.state = state;
        self.attitude_reference = state.base_orientation;
        Ok(())
    }

    /// Advances the plant over `[t_k, t_k + h]` with the joint torques `torque` (N m) held constant
    /// (zero-order hold), in `substeps` RK4 steps of `h / substeps`.
    ///
    /// Applied during the step: joints `torque + disturbance(t)`, base `PD(state) + disturbance(t)`
    /// (each if enabled), both evaluated at every RK4 stage. Returns the record of the step: the state at
    /// `t_k` and the mean applied force (see [`TelemetryRecord`]). Deterministic: the same state and
    /// inputs give bit-identical results.
    ///
    /// On error nothing changes. Real-time: called at 1 kHz; no allocation, no locks, no system calls.
    pub fn step(&mut self, torque: &[f64; N], t_k: f64, h: f64) -> Result<TelemetryRecord<N>, PlantStepError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(PlantStepError::InvalidPeriod { h });
        }
        if !t_k.is_finite() {
            return Err(PlantStepError::InvalidTime { t: t_k });
        }
        if let Some((joint, &value)) = torque.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PlantStepError::NonFiniteTorque { joint, value });
        }
        let start = self.state;
        let dt = h / f64::from(self.substeps);
        let mut state = start;
        let mut base_sum = SV::ZERO;
        let mut joint_sum = [0.0; N];
        for s in 0..self.substeps {
            let t = t_k + f64::from(s) * dt;
            let (next, mean) = rk4_step(&state, t, dt, |t, x| self.evaluate(t, x, torque));
            state = next;
            base_sum += SV::from_na(&mean.base);
            for (sum, m) in joint_sum.iter_mut().zip(joint_array(&mean.joints)) {
                *sum += m;
            }
        }
        if !state.is_finite() {
            return Err(PlantStepError::Diverged { t: t_k });
        }
        self.state = state;
        let inv = 1.0 / f64::from(self.substeps);
        let q = start.base_orientation;
        let base_velocity = SV::from_na(&start.base_velocity);
        Ok(TelemetryRecord {
            t: t_k,
            base_position: V3::from_na(&start.base_position).0,
            base_orientation_wxyz: [q.w, q.i, q.j, q.k],
            base_linear_velocity: base_velocity.lin.0,
            base_angular_velocity: base_velocity.ang.0,
            q: joint_array(&start.q),
            qd: joint_array(&start.qd),
            joint_torque: joint_sum.map(|f| f * inv),
            base_torque: (base_sum.ang * inv).0,
        })
    }

    /// Accelerations and applied force at one integrator stage.
    #[inline]
    fn evaluate(&self, t: f64, x: &State<N>, tau: &[f64; N]) -> StageEvaluation<N> {
        let mut joints = *tau;
        let mut base_torque = V3::ZERO;
        if let Some(pd) = &self.pd {
            let omega = SV::from_na(&x.base_velocity).ang;
            base_torque += pd.torque_kernel(&self.attitude_reference, &x.base_orientation, &omega);
        }
        if let Some(d) = &self.disturbance {
            let (dj, db) = d.at_kernel(t);
            for (j, d) in joints.iter_mut().zip(dj) {
                *j += d;
            }
            base_torque += db;
        }
        let applied = GeneralizedForce { base: SV::angular(base_torque).to_na(), joints: joint_vector(joints) };
        StageEvaluation { acceleration: dynamics::aba(&self.model, x, &applied), applied }
    }

    /// The current state.
    pub fn state(&self) -> &State<N> {
        &self.state
    }

    /// The model (with the configured gravity).
    pub fn model(&self) -> &ArmModel<N> {
        &self.model
    }

    /// The attitude the base PD holds (base-to-world).
    pub fn attitude_reference(&self) -> UnitQuaternion {
        self.attitude_reference
    }

    /// RK4 steps per [`Plant::step`].
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Joint angles (rad): what the controller measures.
    pub fn joint_angles(&self) -> [f64; N] {
        self.state.q.into()
    }

    /// Total linear and angular momentum (world coordinates, angular about the world origin); see
    /// [`dynamics::momentum`].
    pub fn total_momentum(&self) -> Momentum {
        dynamics::momentum(&self.model, &self.state)
    }

    /// Total kinetic energy (J), armature included; see [`dynamics::kinetic_energy`].
    pub fn kinetic_energy(&self) -> f64 {
        dynamics::kinetic_energy(&self.model, &self.state)
    }
}
