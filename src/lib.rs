#![doc = include_str!("../README.md")]

pub mod collision;
pub mod kinematics;
pub mod lattice;
pub mod metric;
pub mod paper;
pub mod planner;
pub mod render;
pub mod scenario;
pub mod search;
pub mod sweep;
pub mod uncertainty;

pub use petgraph;
