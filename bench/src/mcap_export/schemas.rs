//! The JSON schemas of the four channels. Foxglove's JSON-schema reader takes `"type"` as one
//! string per property (a list such as `["number", "null"]` is refused), so a float that may be
//! `null` is typed "number" and says so.

use super::{JOINTS, TOPIC_CONTROLLER_STEP, TOPIC_PLANT_APPLIED, TOPIC_PLANT_STATE, TOPIC_TIMING};
use serde_json::json;

/// What every float property says of `null`.
const NULL_NOTE: &str = "null where the CSV holds a non-finite value (inf or NaN), which JSON cannot hold.";

/// A float property.
fn number(description: &str) -> serde_json::Value {
    json!({ "type": "number", "description": format!("{description}; {NULL_NOTE}") })
}

/// An integer property.
fn integer(description: &str) -> serde_json::Value {
    json!({ "type": "integer", "description": description })
}

/// An object of three named floats.
fn vector(names: [&str; 3], description: &str) -> serde_json::Value {
    let mut properties = serde_json::Map::new();
    for name in names {
        properties.insert(name.to_owned(), json!({ "type": "number" }));
    }
    json!({ "type": "object", "description": format!("{description}; {NULL_NOTE}"), "properties": properties })
}

/// An array of one float per joint.
fn joints(description: &str) -> serde_json::Value {
    json!({
        "type": "array",
        "description": format!("{description}; index i is joint i+1; {NULL_NOTE}"),
        "items": { "type": "number" },
        "minItems": JOINTS,
        "maxItems": JOINTS,
    })
}

/// A channel's schema: an object of `properties`.
fn object(title: &str, description: &str, properties: serde_json::Value) -> serde_json::Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
    })
}

/// (topic, schema name, schema, source file) of each channel, in [`super::TOPICS`] order.
pub(super) fn schemas() -> [(&'static str, &'static str, serde_json::Value, &'static str); 4] {
    let state = object(
        "space_arm.PlantState",
        "The plant's state at the start of cycle k (one telemetry.csv row); t = k*h.",
        json!({
            "t": number("step start time, s (t_s)"),
            "base_position": vector(["x", "y", "z"], "base frame origin in world coordinates, m"),
            "base_orientation": {
                "type": "object",
                "description": format!("base-to-world unit quaternion; {NULL_NOTE}"),
                "properties": {
                    "w": { "type": "number" }, "x": { "type": "number" },
                    "y": { "type": "number" }, "z": { "type": "number" }
                }
            },
            "base_linear_velocity": vector(["x", "y", "z"], "base origin's linear velocity in base coordinates, m/s"),
            "base_angular_velocity": vector(["x", "y", "z"], "base angular velocity in base coordinates, rad/s"),
            "q": joints("joint angles, rad"),
            "qd": joints("joint rates, rad/s"),
        }),
    );
    let applied = object(
        "space_arm.PlantApplied",
        "The mean generalized force the plant applied over [t, t+h] (one telemetry.csv row).",
        json!({
            "t": number("step start time, s (t_s)"),
            "joint_torque": joints("total joint torque: controller torque + disturbance, N m"),
            "base_torque": {
                "type": "array",
                "description": format!("total torque on the base, [x, y, z] in base coordinates: attitude PD + disturbance, N m; {NULL_NOTE}"),
                "items": { "type": "number" },
                "minItems": 3,
                "maxItems": 3
            },
        }),
    );
    let step = object(
        "space_arm.ControllerStep",
        "What the controller saw and computed for one sample (one controller.csv row).",
        json!({
            "cycle": integer("cycle index k of the answered sample"),
            "t": number("sample time, s (t_s)"),
            "status": integer("status bits of the command (ipc_types::status)"),
            "q_err": joints("tracking error q~ = q - q_ref, rad (q_err_i)"),
            "x": joints("transformed velocity error x, rad/s (x_i)"),
            "omega": joints("tracking-differentiator velocity estimate, rad/s (omega_i)"),
            "alpha_q": joints("q funnel half-width alpha_q, rad (alpha_q_i); null (inf in the CSV) for a law without a q funnel"),
            "alpha_x": joints("x funnel half-width alpha_x, rad/s (alpha_x_i)"),
            "tau": joints("commanded joint torque, N m (tau_i)"),
        }),
    );
    let latency = |what: &str| json!({ "type": "integer", "description": format!("{what}, ns; null on a missed or rejected cycle") });
    let flag = |what: &str| json!({ "type": "boolean", "description": what });
    let timing = object(
        "space_arm.CycleTiming",
        "One cycle's latencies and flags (one timing.csv row), as the launcher's histograms take them.",
        json!({
            "cycle": integer("cycle index k"),
            "round_trip_ns": latency("plant took the command - sensor sample published"),
            "compute_ns": latency("controller sent the command - controller took the sample"),
            "sensor_one_way_ns": latency("controller took the sample - sensor sample published"),
            "torque_one_way_ns": latency("plant took the command - controller sent it"),
            "wake_lateness_ns": { "type": "integer", "description": "actual - scheduled wake-up, ns; null in lockstep (no schedule)" },
            "missed": flag("no command by the deadline: the previous torque was held"),
            "rejected": flag("a command came in time but could not be applied: the previous torque was held"),
            "stalled": flag("zero torque applied: the controller was alive but silent past the stall timeout"),
            "status": integer("status bits of the applied command, DEADLINE_MISSED when none came"),
        }),
    );
    [
        (TOPIC_PLANT_STATE, "space_arm.PlantState", state, "telemetry.csv"),
        (TOPIC_PLANT_APPLIED, "space_arm.PlantApplied", applied, "telemetry.csv"),
        (TOPIC_TIMING, "space_arm.CycleTiming", timing, "timing.csv"),
        (TOPIC_CONTROLLER_STEP, "space_arm.ControllerStep", step, "controller.csv"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_schema_property_has_one_type_string_as_foxglove_requires() {
        fn check(schema: &serde_json::Value, at: &str) {
            assert!(schema["type"].is_string(), "{at}: {schema}");
            if let Some(properties) = schema.get("properties").and_then(|p| p.as_object()) {
                for (name, p) in properties {
                    check(p, &format!("{at}.{name}"));
                }
            }
            if let Some(items) = schema.get("items") {
                check(items, &format!("{at}[]"));
            }
        }
        for (topic, _, schema, _) in schemas() {
            assert_eq!(schema["type"], "object");
            check(&schema, topic);
        }
    }
}
