//! Helpers shared by integration tests (a folder, so Cargo does not build it as a test of its
//! own).
#![allow(dead_code)]

pub mod fingerprint;
