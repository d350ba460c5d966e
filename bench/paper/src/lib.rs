//! The paper's reproduction, run through the real plant/controller pair in lockstep: the
//! scenarios' figures and checked claims (`report`), the smallest funnels S1 holds
//! (`feasibility`) and sweeps over a scenario's keys (`sweep`).

pub mod arm_pose;
pub mod claims;
pub mod figures;
pub mod lockstep;
pub mod plots;
pub mod sampled_data_rule;
pub mod sweep;
pub mod sweep_claims;
