//! The page (and the desktop window): an eframe app over quadlab-core.
//!
//! Plain-Rust parts, unit-tested natively: [`lab`] (the working state and its
//! actions), [`flight`] (the run and its bounded records), [`mc`] (Monte
//! Carlo bands of a fit, flown a slice per frame), [`share`] (the URL
//! fragment), [`ring`] (bounded buffers), [`scene`] (3D geometry and
//! cameras), [`exports`] (the downloads offered and their content). The UI
//! parts (compiled for wasm32 or with `--features desktop`): [`App`] here,
//! the panels, [`view3d`] (wgpu paint callback), [`plots`], `download`
//! (the buttons, the browser's Blob and `<a download>`, screen images as
//! PNG) and, in the page only, [`hook`] (`window.quadlab`).

// Natively (tests, the desktop window) some of this is used by the page's
// hook only.
#![cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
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
pub mod lab;
pub mod mc;
pub mod ring;
pub mod scene;
pub mod setup;
pub mod share;

#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
mod download;
#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
mod files;
#[cfg(target_arch = "wasm32")]
pub mod hook;
#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
mod input;
#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
mod panels;
#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
pub mod plots;
#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
mod ui;
#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
pub mod view3d;

#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
pub use ui::App;
