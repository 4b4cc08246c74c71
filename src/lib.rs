//! dynimp: force-controlled contact simulation of a 6-DOF arm, reproducing
//! Hosoyama & Huang (2026), "Hybrid Control of a Six-Degree-of-Freedom Robot
//! Arm Using Dynamic Impedance", Robotics 15(4), 74.
//!
//! Layers (dependencies point one way): [`params`], [`names`], [`math`], [`shape`], [`columns`]
//! -> [`model`] -> [`kinematics`] -> [`ik`], [`dynamics`] -> [`task`] ->
//! [`physics`] (the only user of Rapier) and [`control`] (never touches
//! Rapier) -> [`metrics`], [`health_limits`] -> [`scenario`] (configuration; never imports
//! [`sim`]) -> [`sim`] (the loop and its recorders) -> [`report`] (the writers) ->
//! [`study`] (the executor: every batch of runs) -> [`sweep`];
//! [`crosscheck`] checks [`physics`] against [`dynamics`].
//! [`builtins`] embeds the arm, the shipped scenarios and sweeps; [`provenance`] is
//! the build's git commit ([`PROVENANCE`]); [`console`] is the command
//! line's text output.

pub mod builtins;
pub mod columns;
pub mod console;
pub mod control;
pub mod crosscheck;
pub mod dynamics;
pub mod health_limits;
pub mod ik;
pub mod kinematics;
pub mod math;
pub mod metrics;
pub mod model;
pub mod names;
pub mod params;
pub mod physics;
pub mod provenance;
pub mod report;
pub mod scenario;
pub mod shape;
pub mod sim;
pub mod study;
pub mod sweep;
pub mod task;

pub use provenance::PROVENANCE;
