//! The page (and the desktop window): an eframe app over quadlab-core,
//! compiled for wasm32 or natively with `--features desktop` (and tested
//! natively with it: `cargo test --features desktop`).
//!
//! Plain-Rust parts, unit-tested natively: [`lab`] (the working state and its
//! actions), [`flight`] (the run and its bounded records), [`mc`] (Monte
//! Carlo bands of a fit, flown a slice per frame), [`share`] (the URL
//! fragment), [`ring`] (bounded buffers), [`scene`] (3D geometry and
//! cameras), [`exports`] (the downloads offered and their content). The UI
//! parts: [`App`] here, the panels, [`view3d`] (wgpu paint callback),
//! [`plots`], `download` (the buttons, the browser's Blob and `<a
//! download>`, screen images as PNG) and, in the page only, [`hook`]
//! (`window.quadlab`); what only the hook calls is compiled for wasm32 (and
//! for the tests) alone.

// `!(x > eps)` is meant to catch NaN too; tests set fields of a default
// setup one by one for readability; the fit panel's apply closures are
// spelled out where they are made.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    clippy::field_reassign_with_default,
    clippy::type_complexity
)]

pub mod catalog;
pub mod diag_job;
pub mod exports;
pub mod flight;
pub mod helper;
pub mod lab;
pub mod mc;
pub mod pace;
pub mod ring;
pub mod scene;
pub mod setup;
pub mod share;

mod download;
mod files;
#[cfg(target_arch = "wasm32")]
pub mod hook;
mod input;
mod panels;
pub mod plots;
mod ui;
pub mod view3d;

pub use ui::App;
