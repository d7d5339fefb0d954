//! Splitting a benchmark's pairs into `N` shards for independent jobs (a Slurm array, a Kubernetes
//! Indexed Job), deterministically and balanced by shape.
//!
//! Pairs are grouped by their SOURCE shape (each shard prepares as few shapes as it can), groups
//! larger than the mean shard, `ceil(P / N)` pairs, are cut into chunks of that size, and chunks
//! are dealt largest first to the shard with the fewest pairs so far (the lowest index on ties):
//! the longest-processing-time rule, within 4/3 of the best balance. The split depends only on the
//! list of pairs, so every job of an array computes the same one. Cost `O(P log P)`.

use crate::PipelineError;
use std::collections::BTreeMap;

/// One shard of `count`: `index` in `0..count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = PipelineError;
    /// `I/N` with `0 <= I < N` (0-based, as `SLURM_ARRAY_TASK_ID` and `JOB_COMPLETION_INDEX`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || PipelineError::Invalid(format!("shard '{s}' is not I/N with 0 <= I < N"));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The shard of every pair, given the source shape of each (in the pairs file's order).
pub fn assign_shards(sources: &[&str], count: usize) -> Vec<usize> {
    let p = sources.len();
    let count = count.max(1);
    let cap = p.div_ceil(count).max(1);
    // Pairs of each source, in file order; sources in order of first appearance.
    let mut groups: BTreeMap<&str, (usize, Vec<usize>)> = BTreeMap::new();
    for (i, s) in sources.iter().enumerate() {
        groups.entry(s).or_insert_with(|| (i, Vec::new())).1.push(i);
    }
    let mut chunks: Vec<(usize, Vec<usize>)> = groups
        .into_values()
        .flat_map(|(first, pairs)| {
            pairs
                .chunks(cap)
                .enumerate()
                .map(|(c, ch)| (first * p + c, ch.to_vec()))
                .collect::<Vec<_>>()
        })
        .collect();
    // Largest first; ties by the first pair's position (then the chunk's rank), deterministic.
    chunks.sort_by(|a, b| b.1.len().cmp(&a.1.len()).then(a.0.cmp(&b.0)));
    let mut load = vec![0usize; count];
    let mut shard = vec![0usize; p];
    for (_, ch) in chunks {
        let s = (0..count)
            .min_by_key(|&s| (load[s], s))
            .expect("count >= 1");
        load[s] += ch.len();
        for i in ch {
            shard[i] = s;
        }
    }
    shard
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_pair_once_balanced_and_by_shape() {
        let sources: Vec<String> = (0..100).map(|i| format!("s{}", (i * 7) % 13)).collect();
        let src: Vec<&str> = sources.iter().map(String::as_str).collect();
        for n in [1, 2, 3, 7, 100, 150] {
            let a = assign_shards(&src, n);
            assert_eq!(a.len(), 100);
            assert!(a.iter().all(|&s| s < n));
            let mut load = vec![0; n];
            for &s in &a {
                load[s] += 1;
            }
            let (lo, hi) = (load.iter().min().unwrap(), load.iter().max().unwrap());
            let cap = 100usize.div_ceil(n);
            assert!(*hi <= cap.max(1) * 2 && hi - lo <= cap, "n = {n}: {load:?}");
            assert_eq!(a, assign_shards(&src, n), "deterministic");
        }
        // Two shards of 13 sources: each source's pairs stay together when they fit.
        let a = assign_shards(&src, 2);
        for s in &src {
            let shards: std::collections::BTreeSet<usize> = src
                .iter()
                .zip(&a)
                .filter(|(x, _)| *x == s)
                .map(|(_, &k)| k)
                .collect();
            assert_eq!(shards.len(), 1, "{s} split");
        }
    }

    #[test]
    fn shard_specs_parse_and_refuse() {
        assert_eq!(
            "2/5".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 5 }
        );
        for bad in ["5/5", "1/0", "x/2", "3", "-1/2", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
