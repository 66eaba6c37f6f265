//! What the test binaries share, and the benches and examples by `#[path]`.

// Every binary uses only some of these.
#![allow(dead_code)]

pub mod beam;
