#![doc = include_str!("../README.md")]

pub mod lattice;
pub mod search;

pub use petgraph;
