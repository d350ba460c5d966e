//! The plant's dynamics against an independent implementation: Pinocchio 4.1 on the same URDF.
//!
//! `tests/data/pinocchio_reference.csv` holds 24 random states (every 4th with gravity on) with
//! Pinocchio's ABA, nonlinear effects and CRBA, written by `tests/data/pinocchio_reference.py`.

mod common;

use plant::dynamics::{aba, crba, rnea_bias};
use plant::math::{JointVector, UnitQuaternion, Vector3, Vector6};
use plant::state::{GeneralizedForce, State};

struct Case {
    gravity_z: f64,
    state: State<6>,
    force: GeneralizedForce<6>,
    aba: [f64; 12],
    bias: [f64; 12],
    mass: [f64; 144],
}

fn read_cases() -> Vec<Case> {
    common::reference_rows("pinocchio_reference.csv")
        .into_iter()
        .map(|v| {
            assert_eq!(v.len(), 8 + 18 + 12 + 12 + 12 + 144);
            let quat = nalgebra::Quaternion::new(v[4], v[5], v[6], v[7]);
            Case {
                gravity_z: v[0],
                state: State {
                    base_position: Vector3::new(v[1], v[2], v[3]),
                    base_orientation: UnitQuaternion::from_quaternion(quat),
                    base_velocity: Vector6::from_column_slice(&v[8..14]),
                    q: JointVector::from_column_slice(&v[14..20]),
                    qd: JointVector::from_column_slice(&v[20..26]),
                },
                force: GeneralizedForce {
                    base: Vector6::from_column_slice(&v[26..32]),
                    joints: JointVector::from_column_slice(&v[32..38]),
                },
                aba: v[38..50].try_into().expect("12 values"),
                bias: v[50..62].try_into().expect("12 values"),
                mass: v[62..206].try_into().expect("144 values"),
            }
        })
        .collect()
}

fn relative_error(ours: &[f64], theirs: &[f64]) -> f64 {
    let scale = theirs.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    ours.iter().zip(theirs).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale
}

#[test]
fn aba_crba_and_bias_match_pinocchio_on_the_space_arm() {
    let cases = read_cases();
    assert_eq!(cases.len(), 24);
    let base_model = common::space_arm();
    let mut worst = [0.0f64; 3];
    for (k, case) in cases.iter().enumerate() {
        let model = base_model.clone().with_gravity(Vector3::new(0.0, 0.0, case.gravity_z));
        let a = aba(&model, &case.state, &case.force);
        let ours_a: Vec<f64> = a.base.iter().chain(a.joints.iter()).copied().collect();
        let b = rnea_bias(&model, &case.state);
        let ours_b: Vec<f64> = b.base.iter().chain(b.joints.iter()).copied().collect();
        let m = crba(&model, &case.state.q);
        let ours_m: Vec<f64> = (0..144).map(|i| m.get(i / 12, i % 12).expect("in range")).collect();
        let errors = [
            relative_error(&ours_a, &case.aba),
            relative_error(&ours_b, &case.bias),
            relative_error(&ours_m, &case.mass),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            *w = w.max(e);
        }
        assert!(
            errors.iter().all(|&e| e < 1e-10),
            "case {k}: relative errors aba {:.2e}, bias {:.2e}, crba {:.2e}",
            errors[0],
            errors[1],
            errors[2]
        );
    }
    println!("worst relative error vs Pinocchio: aba {:.2e}, bias {:.2e}, crba {:.2e}", worst[0], worst[1], worst[2]);
}
