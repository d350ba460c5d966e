//! Helpers shared by the plant's integration tests: a seeded PRNG, model paths, random states.
#![allow(dead_code)] // each test file uses a different subset

use std::path::PathBuf;

use plant::math::{JointVector, UnitQuaternion, Vector3, Vector6};
use plant::model::ArmModel;
use plant::state::{GeneralizedForce, State};

/// xorshift64* (Vigna 2016): small, seeded, and the same on every machine.
pub struct XorShift(u64);

impl XorShift {
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
}

pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn space_arm_path() -> PathBuf {
    workspace_root().join("models/space_arm.urdf")
}

pub fn test_data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// The rows of a reference CSV in `tests/data` (Pinocchio's, with `#` comment lines), as numbers.
pub fn reference_rows(name: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(test_data(name)).unwrap_or_else(|e| panic!("reference data {name}: {e}"));
    let body: String = text.lines().filter(|l| !l.starts_with('#')).collect::<Vec<_>>().join("\n");
    csv::Reader::from_reader(body.as_bytes())
        .records()
        .map(|record| record.expect("well-formed CSV").iter().map(|x| x.parse().expect("a number")).collect())
        .collect()
}

pub fn space_arm() -> ArmModel<6> {
    ArmModel::from_urdf_file(space_arm_path()).expect("models/space_arm.urdf loads")
}

pub fn random_state<const N: usize>(rng: &mut XorShift) -> State<N> {
    let axis = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    State {
        base_position: Vector3::from_fn(|_, _| rng.uniform(-3.0, 3.0)),
        base_orientation: UnitQuaternion::from_scaled_axis(axis * 2.0),
        base_velocity: Vector6::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
        q: JointVector::<N>::from_fn(|_, _| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)),
        qd: JointVector::<N>::from_fn(|_, _| rng.uniform(-2.0, 2.0)),
    }
}

pub fn random_force<const N: usize>(rng: &mut XorShift) -> GeneralizedForce<N> {
    GeneralizedForce {
        base: Vector6::from_fn(|_, _| rng.uniform(-20.0, 20.0)),
        joints: JointVector::<N>::from_fn(|_, _| rng.uniform(-20.0, 20.0)),
    }
}
