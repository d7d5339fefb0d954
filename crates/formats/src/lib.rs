//! The plain files tofu exchanges, read and written without any linear algebra (this crate depends
//! on no solver, so its readers can be fuzzed in seconds of build time):
//!
//! - [`matrix`]: vertex functions and dense matrices, as whitespace `.txt` or `.npy` of any numeric
//!   dtype, byte order and memory order;
//! - [`diagram`]: persistence diagrams as CSV (`birth,death[,birth_vertex,death_vertex]`);
//! - [`dataset`]: benchmark datasets — pairs files, 1-based `.vts` correspondences, per-shape
//!   landmark files and landmark pairs;
//! - [`output`]: the outputs of one command, staged beside their destinations and committed all
//!   together at the end, or none of them; no output may overwrite an input, and special files
//!   (`/dev/stdout`, FIFOs, symlinks) are written through rather than replaced.
//! - [`records`]: the per-pair records of a benchmark run, which shards hand to the merge and
//!   interrupted runs resume from.
//!
//! Every reader has a `parse_*` form on bytes (with the name used in messages) and a `read_*` form
//! on a path. Errors are one line that names the file and, where there is one, the line:
//! `f.txt: line 3: 'x' is not a number`. Nothing is allocated from a count a file declares before
//! the file is seen to hold that much data.
#![deny(missing_docs)]

pub mod dataset;
pub mod diagram;
mod error;
pub mod matrix;
pub mod output;
pub mod records;

pub use error::FormatError;
