//! Helpers shared by several test crates (`mod common;`). Each crate uses only some of them.

#![allow(dead_code, reason = "each test crate uses only some of these helpers")]

#[cfg(all(feature = "scenario", feature = "plot"))]
pub(crate) mod examples;
pub(crate) mod graphs;
#[cfg(feature = "arm")]
pub(crate) mod kinematics;
pub(crate) mod lazy;
#[cfg(feature = "sweep")]
pub(crate) mod records;
pub(crate) mod search;
