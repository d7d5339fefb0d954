//! Viridis colours for vertex functions written into PLY files.

/// Sixteen samples of matplotlib's viridis (perceptually uniform), interpolated linearly.
const VIRIDIS: [[f64; 3]; 16] = [
    [0.267, 0.005, 0.329],
    [0.283, 0.073, 0.404],
    [0.283, 0.141, 0.458],
    [0.270, 0.205, 0.500],
    [0.245, 0.265, 0.528],
    [0.217, 0.322, 0.545],
    [0.190, 0.375, 0.556],
    [0.165, 0.426, 0.558],
    [0.143, 0.476, 0.558],
    [0.122, 0.525, 0.556],
    [0.120, 0.574, 0.544],
    [0.166, 0.622, 0.519],
    [0.275, 0.667, 0.475],
    [0.431, 0.710, 0.407],
    [0.626, 0.747, 0.302],
    [0.993, 0.906, 0.144],
];

/// The viridis colour of each value, with the range `[min, max]` of the values mapped to the ends.
pub fn viridis(values: &[f64]) -> Vec<[u8; 3]> {
    let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let span = if hi > lo { hi - lo } else { 1.0 };
    values
        .iter()
        .map(|&v| {
            let t = ((v - lo) / span).clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
            let i = (t.floor() as usize).min(VIRIDIS.len() - 2);
            let u = t - i as f64;
            let c = |d: usize| {
                let x = VIRIDIS[i][d] * (1.0 - u) + VIRIDIS[i + 1][d] * u;
                (x * 255.0).round().clamp(0.0, 255.0) as u8
            };
            [c(0), c(1), c(2)]
        })
        .collect()
}
