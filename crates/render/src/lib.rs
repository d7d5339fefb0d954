//! # tofu-render
//!
//! Pictures of functions on surfaces, persistence diagrams and error curves, and self-contained HTML reports.
#![deny(missing_docs)]
