#![doc = include_str!("../README.md")]

pub mod kinematics;
pub mod lattice;
pub mod metric;
pub mod search;

pub use petgraph;
