//! Figures of the paper's kinds, composed from renderings, titles and colour bars:
//! functions on several shapes with one shared colour scale (Figs. 1, 6), and texture transfer
//! through one or more maps (Figs. 4, 8-10).

use crate::colormap::{colorize, ColorMap, Rgb, ValueRange};
use crate::image::Image;
use crate::plot::{colorbar, titled};
use crate::raster::{render, RenderOptions};
use crate::texture::pull_back_colors;
use crate::RenderError;
use tofu_geometry::TriMesh;

/// One titled panel per `(title, mesh, values)`, side by side, all coloured with `map` over one
/// shared range (`range` resolved over the concatenation of all the values, so equal colours mean
/// equal values across panels); each panel is drawn with `options` (its width and height are one
/// panel's, without the 36-pixel title strip). With `colorbar_label`, a 70-pixel colour bar with
/// that label spans the row underneath. Output:
/// `(panels * options.width) x (36 + options.height [+ 70])`.
///
/// # Errors
/// [`RenderError::InvalidInput`] if there is no panel, a panel's values do not have one value per
/// vertex (naming the panel), a value is not finite, or the options are bad.
pub fn function_row(
    panels: &[(&str, &TriMesh, &[f64])],
    map: ColorMap,
    range: ValueRange,
    options: &RenderOptions,
    colorbar_label: Option<&str>,
) -> Result<Image, RenderError> {
    if panels.is_empty() {
        return Err(RenderError::invalid("a figure needs at least one panel"));
    }
    for (title, mesh, f) in panels {
        if f.len() != mesh.n_vertices() {
            return Err(RenderError::invalid(format!(
                "panel '{title}': {} values for a mesh of {} vertices",
                f.len(),
                mesh.n_vertices()
            )));
        }
    }
    let all: Vec<f64> = panels.iter().flat_map(|p| p.2.iter().copied()).collect();
    let (lo, hi) = range.resolve(&all)?;
    let mut images = Vec::with_capacity(panels.len());
    for (title, mesh, f) in panels {
        let colors = colorize(f, map, ValueRange::Given(lo, hi))?;
        images.push(titled(&render(mesh, &colors, options)?, title)?);
    }
    let row = Image::hstack(&images, [255; 4])?;
    match colorbar_label {
        Some(label) => {
            let bar = colorbar(map, lo, hi, label, row.width().max(160), 70)?;
            Image::vstack(&[row, bar], [255; 4])
        }
        None => Ok(row),
    }
}

/// Texture transfer: the target (shape 1) with its texture `colors_1`, titled `target_title`, then
/// for each `(title, p2p_21)` the source (shape 2) coloured by `colors_1[p2p_21[i]]` (see
/// [`pull_back_colors`]), each panel drawn with `options`. Output:
/// `((1 + maps) * options.width) x (36 + options.height)`.
///
/// # Errors
/// [`RenderError::InvalidInput`] if `colors_1` does not have one colour per target vertex, a map
/// does not have one entry per source vertex or names a vertex out of range (naming the map), or
/// the options are bad.
pub fn texture_transfer_row(
    target: (&str, &TriMesh, &[Rgb]),
    source: &TriMesh,
    maps: &[(&str, &[usize])],
    options: &RenderOptions,
) -> Result<Image, RenderError> {
    let (target_title, mesh_1, colors_1) = target;
    if colors_1.len() != mesh_1.n_vertices() {
        return Err(RenderError::invalid(format!(
            "{} texture colours for a target of {} vertices",
            colors_1.len(),
            mesh_1.n_vertices()
        )));
    }
    let mut images = vec![titled(&render(mesh_1, colors_1, options)?, target_title)?];
    for (title, p2p_21) in maps {
        if p2p_21.len() != source.n_vertices() {
            return Err(RenderError::invalid(format!(
                "map '{title}': {} entries for a source of {} vertices",
                p2p_21.len(),
                source.n_vertices()
            )));
        }
        let colors_2 = pull_back_colors(colors_1, p2p_21)
            .map_err(|e| RenderError::invalid(format!("map '{title}': {e}")))?;
        images.push(titled(&render(source, &colors_2, options)?, title)?);
    }
    Image::hstack(&images, [255; 4])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::coordinate_colors;

    fn opts() -> RenderOptions {
        RenderOptions {
            width: 160,
            height: 120,
            ..Default::default()
        }
    }

    #[test]
    fn rows_have_the_documented_sizes_and_share_one_scale() {
        let m = tofu_geometry::shapes::icosphere(2);
        let f: Vec<f64> = m.vertices().iter().map(|p| p[1]).collect();
        let g: Vec<f64> = f.iter().map(|v| v * 0.5).collect();
        let im = function_row(
            &[("f", &m, &f), ("f / 2", &m, &g)],
            ColorMap::Viridis,
            ValueRange::Auto,
            &opts(),
            Some("value"),
        )
        .unwrap();
        assert_eq!((im.width(), im.height()), (320, 36 + 120 + 70));
        // The halved function is paler at its top than the original: one shared scale.
        let top = |x0: u32| {
            (36..156)
                .find_map(|y| im.get(x0 + 80, y).filter(|p| *p != [255; 4]))
                .unwrap()
        };
        assert_ne!(top(0), top(160));
        let bad = function_row(
            &[("short", &m, &f[1..])],
            ColorMap::Viridis,
            ValueRange::Auto,
            &opts(),
            None,
        );
        assert!(bad.unwrap_err().to_string().contains("'short'"));
        assert!(function_row(&[], ColorMap::Viridis, ValueRange::Auto, &opts(), None).is_err());
    }

    #[test]
    fn texture_rows_pull_back_through_each_map() {
        let m = tofu_geometry::shapes::icosphere(2);
        let n = m.n_vertices();
        let tex = coordinate_colors(&m);
        let id: Vec<usize> = (0..n).collect();
        let zero = vec![0usize; n];
        let im = texture_transfer_row(
            ("target", &m, &tex),
            &m,
            &[("identity", &id), ("constant", &zero)],
            &opts(),
        )
        .unwrap();
        assert_eq!((im.width(), im.height()), (480, 156));
        // The identity panel is the target panel again (below the title strips).
        for y in 36..156 {
            for x in 0..160 {
                assert_eq!(im.get(x, y), im.get(x + 160, y));
            }
        }
        let far = vec![n; n];
        let e = texture_transfer_row(("t", &m, &tex), &m, &[("far", &far)], &opts()).unwrap_err();
        assert!(e.to_string().contains("'far'"), "{e}");
        assert!(texture_transfer_row(("t", &m, &tex[1..]), &m, &[], &opts()).is_err());
    }
}
