//! One telemetry record per plant step, and its CSV form for the run logs.

use std::io::{self, Write};

/// CSV header of [`TelemetryRecord<6>`] (the paper's 6-joint arm). Column meanings: `plant/README.md`.
pub const CSV_HEADER: &str = "t_s,\
base_px_m,base_py_m,base_pz_m,\
base_qw,base_qx,base_qy,base_qz,\
base_vx_mps,base_vy_mps,base_vz_mps,\
base_wx_radps,base_wy_radps,base_wz_radps,\
q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,\
qd1_radps,qd2_radps,qd3_radps,qd4_radps,qd5_radps,qd6_radps,\
tau1_nm,tau2_nm,tau3_nm,tau4_nm,tau5_nm,tau6_nm,\
base_tau_x_nm,base_tau_y_nm,base_tau_z_nm";

/// What one plant step reports.
///
/// The state columns are the state at the **start** of the step, `t` (the sample the controller saw);
/// the force columns are the mean generalized force applied over `[t, t + h]` (the RK4-weighted mean
/// over all sub-steps, i.e. the force the integration actually used).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TelemetryRecord<const N: usize> {
    /// Step start time (s).
    pub t: f64,
    /// Base frame origin in world coordinates (m).
    pub base_position: [f64; 3],
    /// Base orientation, base-to-world unit quaternion, as `[w, x, y, z]`.
    pub base_orientation_wxyz: [f64; 4],
    /// Base origin's linear velocity in base coordinates (m/s).
    pub base_linear_velocity: [f64; 3],
    /// Base angular velocity in base coordinates (rad/s).
    pub base_angular_velocity: [f64; 3],
    /// Joint angles (rad).
    pub q: [f64; N],
    /// Joint rates (rad/s).
    pub qd: [f64; N],
    /// Total joint torque over the step: controller torque + disturbance (N m).
    pub joint_torque: [f64; N],
    /// Total torque on the base over the step: attitude PD + disturbance (N m, base coordinates).
    /// The base has no force channel: its applied linear force is always zero.
    pub base_torque: [f64; 3],
}

impl<const N: usize> TelemetryRecord<N> {
    /// Number of CSV columns: `17 + 3N`.
    pub const COLUMNS: usize = 17 + 3 * N;

    /// Writes the CSV header line (with `\n`) for `N` joints; for `N = 6` it is [`CSV_HEADER`].
    pub fn write_csv_header(out: &mut impl Write) -> io::Result<()> {
        out.write_all(
            b"t_s,base_px_m,base_py_m,base_pz_m,base_qw,base_qx,base_qy,base_qz,\
base_vx_mps,base_vy_mps,base_vz_mps,base_wx_radps,base_wy_radps,base_wz_radps",
        )?;
        for (prefix, unit) in [("q", "rad"), ("qd", "radps"), ("tau", "nm")] {
            for i in 1..=N {
                write!(out, ",{prefix}{i}_{unit}")?;
            }
        }
        out.write_all(b",base_tau_x_nm,base_tau_y_nm,base_tau_z_nm\n")
    }

    /// Writes this record as one CSV line (with `\n`).
    ///
    /// Numbers are printed in the shortest form that parses back to the same `f64` (plain decimal for
    /// magnitudes in [1e-4, 1e15), exponent form otherwise). No heap allocation: pass a buffered writer
    /// or a preallocated `Vec<u8>`.
    pub fn write_csv_row(&self, out: &mut impl Write) -> io::Result<()> {
        write_number(out, self.t)?;
        for group in self.groups() {
            for &v in group {
                out.write_all(b",")?;
                write_number(out, v)?;
            }
        }
        out.write_all(b"\n")
    }

    /// Appends this record's numbers, in the CSV's column order, as little-endian `f64`s: the
    /// row of the binary twin of `telemetry.csv` (`pair_runtime::records::binary_twin`).
    pub fn write_f64_row(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.t.to_le_bytes());
        for group in self.groups() {
            group.iter().for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        }
    }

    /// The columns after `t`, in the CSV's order.
    fn groups(&self) -> [&[f64]; 8] {
        [
            &self.base_position,
            &self.base_orientation_wxyz,
            &self.base_linear_velocity,
            &self.base_angular_velocity,
            &self.q,
            &self.qd,
            &self.joint_torque,
            &self.base_torque,
        ]
    }
}

/// Whether a telemetry number is written in plain decimal (`{v}`): zero, the non-finite values
/// and magnitudes in [1e-4, 1e15); the others take exponent notation (`{v:e}`), so a line stays
/// short.
pub fn in_plain_form(v: f64) -> bool {
    v == 0.0 || (1e-4..1e15).contains(&v.abs()) || !v.is_finite()
}

/// Shortest round-trip form, in the notation [`in_plain_form`] chooses.
fn write_number(out: &mut impl Write, v: f64) -> io::Result<()> {
    // std's `{v}` and `{v:e}`, byte for byte, in half the time (the writer thread's main work).
    if in_plain_form(v) { float_text::write_plain(out, v) } else { float_text::write_exponent(out, v) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SPACE_ARM_JOINTS;

    #[test]
    fn the_generic_header_equals_the_documented_constant_for_six_joints() {
        let mut buf = Vec::new();
        TelemetryRecord::<SPACE_ARM_JOINTS>::write_csv_header(&mut buf).expect("writing to a Vec cannot fail");
        assert_eq!(String::from_utf8(buf).expect("ASCII"), format!("{CSV_HEADER}\n"));
        assert_eq!(CSV_HEADER.split(',').count(), TelemetryRecord::<SPACE_ARM_JOINTS>::COLUMNS);
    }

    #[test]
    fn numbers_round_trip_through_the_row_format() {
        for v in [0.0, -0.0, 1.0, 0.1, 1e-4, 9.99e-5, 1.234e-12, -3.5e20, 123456.789, f64::MIN_POSITIVE] {
            let mut buf = Vec::new();
            write_number(&mut buf, v).expect("writing to a Vec cannot fail");
            let text = String::from_utf8(buf).expect("ASCII");
            assert_eq!(text.parse::<f64>().expect("parses"), v, "{text}");
            assert!(text.len() <= 24, "{text}");
        }
    }

    #[test]
    fn a_binary_twin_row_holds_the_numbers_its_csv_row_reads_back_to_in_column_order() {
        let mut k = 0.0f64;
        let mut next = || {
            k += 1.0;
            (k * 0.37).sin() * 10f64.powf(k % 9.0 - 6.0)
        };
        let record = TelemetryRecord::<SPACE_ARM_JOINTS> {
            t: next(),
            base_position: [next(), next(), next()],
            base_orientation_wxyz: [next(), next(), next(), next()],
            base_linear_velocity: [next(), next(), next()],
            base_angular_velocity: [next(), next(), next()],
            q: std::array::from_fn(|_| next()),
            qd: std::array::from_fn(|_| next()),
            joint_torque: std::array::from_fn(|_| next()),
            base_torque: [next(), -0.0, f64::INFINITY],
        };
        let (mut text, mut binary) = (Vec::new(), Vec::new());
        record.write_csv_row(&mut text).expect("writing to a Vec cannot fail");
        record.write_f64_row(&mut binary);
        let from_text: Vec<u64> = std::str::from_utf8(&text)
            .unwrap()
            .trim_end()
            .split(',')
            .map(|c| c.parse::<f64>().unwrap().to_bits())
            .collect();
        let from_binary: Vec<u64> = binary.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().unwrap())).collect();
        assert_eq!(from_binary, from_text);
        assert_eq!(from_binary.len(), TelemetryRecord::<SPACE_ARM_JOINTS>::COLUMNS);
    }
}
