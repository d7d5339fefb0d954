//! The functional-map settings every matching command (`match`, `bench`, `demo`) shares: the map's
//! size, ZoomOut's final size, the descriptor protocol and the solve's weights, parsed and checked
//! once into [`PipelineOptions`].

use crate::error::CliError;
use clap::Args as ClapArgs;
use tofu_fmaps::descriptors::DescriptorOptions;
use tofu_fmaps::solve::{SolveOptions, MAX_UNKNOWNS};
use tofu_geometry::descriptors::MAX_SIGNATURE_VALUES;

/// ZoomOut's final size when `--zoomout-to` is not given.
const DEFAULT_ZOOMOUT_TO: usize = 100;

/// The largest ratio of two positive weights: a term weighted below `1 / MAX_WEIGHT_RATIO` of
/// another is lost to the rounding of the solve's normal equations (double precision keeps about
/// 16 digits), which then fails or ignores it.
const MAX_WEIGHT_RATIO: f64 = 1e12;
use tofu_pipeline::PipelineOptions;

/// Matching settings (flattened into the commands' arguments).
#[derive(ClapArgs, Debug, Clone)]
pub struct MatchingArgs {
    /// Size of the initial functional map (k x k).
    #[arg(short, default_value_t = 50)]
    pub k: usize,
    /// Final size of ZoomOut (default 100; above -k).
    #[arg(long)]
    pub zoomout_to: Option<usize>,
    /// Eigenpairs the WKS and wave kernel maps are computed from (pyFM's k_descr; at least 3).
    #[arg(long, default_value_t = DescriptorOptions::default().k)]
    pub descriptor_k: usize,
    /// Energies of the WKS grid; they set the bandwidth sigma = w (e_max - e_min) / energies
    /// (pyFM's n_descr).
    #[arg(long, default_value_t = DescriptorOptions::default().n_energies)]
    pub energies: usize,
    /// Keep every N-th energy of the grid (pyFM's subsample_step): energies / N columns per block.
    #[arg(long, default_value_t = DescriptorOptions::default().step)]
    pub energy_step: usize,
    /// Bandwidth factor w of the WKS.
    #[arg(long, default_value_t = DescriptorOptions::default().sigma_factor)]
    pub sigma_factor: f64,
    /// Spread the WKS energies over the whole log-spectrum instead of pyFM's shrunk grid.
    #[arg(long)]
    pub full_wks: bool,
    /// Weight of descriptor preservation in the solve.
    #[arg(long, default_value_t = SolveOptions::default().w_desc)]
    pub w_desc: f64,
    /// Weight of Laplacian commutativity in the solve.
    #[arg(long, default_value_t = SolveOptions::default().w_lap)]
    pub w_lap: f64,
    /// Weight of descriptor-operator commutativity in the solve.
    #[arg(long, default_value_t = SolveOptions::default().w_comm)]
    pub w_comm: f64,
    /// Weight of the orientation-preserving term (Ren et al. 2018, pyFM's w_orient); 0 for none.
    #[arg(long, default_value_t = tofu_pipeline::DEFAULT_W_ORIENT)]
    pub w_orient: f64,
}

impl MatchingArgs {
    /// The pipeline settings, every number checked.
    ///
    /// # Errors
    /// A message naming the option when a size is 0, `--zoomout-to` does not exceed `-k`,
    /// `--descriptor-k` is below 3 (the WKS spans two distinct nonzero eigenvalues), `--energies`
    /// is more than a descriptor may hold, a weight is negative or not finite, or two positive
    /// weights are more than [`MAX_WEIGHT_RATIO`] apart.
    pub fn options(&self) -> Result<PipelineOptions, CliError> {
        let bad = |opt: &str, what: String| CliError::usage(format!("{opt}: {what}"));
        if self.k < 2 {
            return Err(bad("-k", format!("must be at least 2, got {}", self.k)));
        }
        // Compared with the root: k * k overflows for k >= 2^32.
        if self.k > MAX_UNKNOWNS.isqrt() {
            return Err(bad(
                "-k",
                format!(
                    "{} is too large: the functional-map solve is dense in its k^2 unknowns, at \
                     most {MAX_UNKNOWNS} (k <= {}); reach larger sizes with --zoomout-to",
                    self.k,
                    MAX_UNKNOWNS.isqrt()
                ),
            ));
        }
        let zoomout_to = match self.zoomout_to {
            None => DEFAULT_ZOOMOUT_TO.max(self.k),
            Some(z) if z <= self.k => {
                return Err(bad(
                    "--zoomout-to",
                    format!(
                        "{z} is {} -k {}: ZoomOut only grows a map",
                        if z < self.k { "below" } else { "equal to" },
                        self.k
                    ),
                ))
            }
            Some(z) => z,
        };
        if self.descriptor_k < 3 {
            return Err(bad(
                "--descriptor-k",
                format!(
                    "must be at least 3 (the WKS needs two distinct nonzero eigenvalues), got {}",
                    self.descriptor_k
                ),
            ));
        }
        if self.energies == 0 {
            return Err(bad("--energies", "must be at least 1".into()));
        }
        if self.energies > MAX_SIGNATURE_VALUES {
            // Even one vertex could not hold the WKS (the mesh's size is checked when known).
            return Err(bad(
                "--energies",
                format!(
                    "{} is more than the {MAX_SIGNATURE_VALUES} values a descriptor may hold",
                    self.energies
                ),
            ));
        }
        if self.energy_step == 0 {
            return Err(bad("--energy-step", "must be at least 1".into()));
        }
        if !(self.sigma_factor.is_finite() && self.sigma_factor > 0.0) {
            return Err(bad(
                "--sigma-factor",
                format!("must be positive and finite, got {}", self.sigma_factor),
            ));
        }
        for (opt, w) in [
            ("--w-desc", self.w_desc),
            ("--w-lap", self.w_lap),
            ("--w-comm", self.w_comm),
            ("--w-orient", self.w_orient),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return Err(bad(
                    opt,
                    format!("must be non-negative and finite, got {w}"),
                ));
            }
        }
        if self.w_desc + self.w_lap + self.w_comm + self.w_orient <= 0.0 {
            return Err(CliError::usage(
                "--w-desc, --w-lap, --w-comm, --w-orient: at least one weight must be positive",
            ));
        }
        let positive = [
            ("--w-desc", self.w_desc),
            ("--w-lap", self.w_lap),
            ("--w-comm", self.w_comm),
            ("--w-orient", self.w_orient),
        ]
        .into_iter()
        .filter(|(_, w)| *w > 0.0);
        let largest = positive.clone().max_by(|a, b| a.1.total_cmp(&b.1));
        let smallest = positive.min_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some((hi_opt, hi)), Some((lo_opt, lo))) = (largest, smallest) {
            if hi / lo > MAX_WEIGHT_RATIO {
                return Err(CliError::usage(format!(
                    "{hi_opt} {hi:e} and {lo_opt} {lo:e} are more than {MAX_WEIGHT_RATIO:e} apart: \
                     the smaller term is lost to the solve's rounding (set {lo_opt} to 0 to drop it)"
                )));
            }
        }
        Ok(PipelineOptions {
            k: self.k,
            zoomout_to,
            descriptors: DescriptorOptions {
                k: self.descriptor_k,
                n_energies: self.energies,
                step: self.energy_step,
                sigma_factor: self.sigma_factor,
                shrink: !self.full_wks,
            },
            solve: SolveOptions {
                w_desc: self.w_desc,
                w_lap: self.w_lap,
                w_comm: self.w_comm,
                w_orient: self.w_orient,
                ..SolveOptions::default()
            },
            ..PipelineOptions::default()
        })
    }
}
