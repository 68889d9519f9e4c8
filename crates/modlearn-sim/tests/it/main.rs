//! The simulator's test suite, one binary (SPEC v1 sections 1–7, 10, 11):
//!
//! - `snapshots`: every motion, gravity and observation rule as ASCII
//!   pictures before and after (`UPDATE_EXPECT=1` rewrites them);
//! - `properties`: thousands of random episodes, every action replayed on a
//!   plain reference model and the world invariants checked after it;
//! - `differential`: the fast move decision (local tests + search) against a
//!   plain BFS, on configurations up to thousands of modules;
//! - `legality`: the legality query of all eight moves against the plain
//!   per-direction check of `reference`, over thousands of random states;
//! - `determinism` and `trace`: same seed, same bytes; the SPEC section 11
//!   format, byte for byte, and traces that replay on the reference model;
//! - `scenario`: scenario parsing and its errors (file:line:column: reason);
//! - `course`: generated obstacle courses, valid and deterministic per seed;
//! - `tasks`: tasks and sensors (SPEC v3 section 13) against a plain reference;
//! - `turn_start`: decision timing `turn-start` (SPEC v2 section 6) against
//!   the reference model, and `Stepper::step_turn` against the episode loop.

mod course;
mod determinism;
mod differential;
mod legality;
mod properties;
mod scenario;
mod snapshots;
mod support;
mod tasks;
mod trace;
mod turn_start;
