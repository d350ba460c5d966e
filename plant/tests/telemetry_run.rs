//! A run of the S1 plant under a constant torque writes telemetry whose columns are the ones
//! documented in plant/README.md, with rows that parse and are finite.

mod common;

use plant::Plant;
use plant::config::PlantConfig;
use plant::telemetry::{CSV_HEADER, TelemetryRecord};

/// Column names from the table under "## Telemetry columns" in plant/README.md: the first `code` span
/// of every table row of that section.
fn documented_columns() -> Vec<String> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("plant/README.md");
    readme
        .lines()
        .skip_while(|l| *l != "## Telemetry columns")
        .skip(1)
        .take_while(|l| !l.starts_with("## "))
        .filter(|l| l.starts_with("| `"))
        .map(|l| l.split('`').nth(1).expect("a code span").to_owned())
        .collect()
}

#[test]
fn an_s1_run_under_constant_torque_writes_documented_parseable_finite_columns() {
    let config = PlantConfig::default();
    let model = config.load_model::<6>(common::workspace_root()).expect("model loads");
    let mut plant = Plant::new(model, &config).expect("valid configuration");
    let (h, steps) = (1e-3, 2000);
    let mut out = Vec::with_capacity(steps * 400);
    TelemetryRecord::<6>::write_csv_header(&mut out).expect("writing to a Vec cannot fail");
    let mut last_q = [0.0; 6];
    for k in 0..steps {
        let record = plant.step(&[2.0; 6], k as f64 * h, h).expect("finite step");
        record.write_csv_row(&mut out).expect("writing to a Vec cannot fail");
        last_q = record.q;
    }

    let documented = documented_columns();
    assert_eq!(documented.join(","), CSV_HEADER, "README table and CSV_HEADER disagree");

    let mut reader = csv::Reader::from_reader(out.as_slice());
    let header: Vec<String> = reader.headers().expect("a header").iter().map(str::to_owned).collect();
    assert_eq!(header, documented);
    let mut rows = 0;
    for (k, row) in reader.records().enumerate() {
        let row = row.expect("well-formed row");
        assert_eq!(row.len(), TelemetryRecord::<6>::COLUMNS);
        let values: Vec<f64> = row.iter().map(|v| v.parse().expect("a number")).collect();
        assert!(values.iter().all(|v| v.is_finite()), "row {k} has a non-finite value");
        assert_eq!(values[0], k as f64 * h, "t_s is the step start time");
        let quat_norm = values[4..8].iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((quat_norm - 1.0).abs() < 1e-12, "row {k}: base quaternion norm {quat_norm}");
        // Joint torque = the constant 2 N m plus the 0.1 N m disturbance.
        assert!(values[26..32].iter().all(|tau| (tau - 2.0).abs() <= 0.1 + 1e-12), "row {k}");
        rows += 1;
    }
    assert_eq!(rows, steps);
    assert!(last_q.iter().any(|q| q.abs() > 0.1), "the arm moved: {last_q:?}");
}
