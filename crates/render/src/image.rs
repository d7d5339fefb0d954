//! An RGBA8 pixel buffer: what the rasteriser and the bitmap plots produce, PNG encoding, and
//! side-by-side composition.

use crate::RenderError;
use std::path::Path;

/// Largest width or height accepted anywhere in this crate (pixels).
pub const MAX_SIDE: u32 = 16384;

/// Most pixels (`width x height`) of one image anywhere in this crate: `2^26`, 256 MiB of RGBA.
/// A 16384 x 4096 strip fits; a 16384 x 16384 square does not.
pub const MAX_PIXELS: u64 = 1 << 26;

/// An image of `width x height` pixels, row-major from the top-left, straight (not premultiplied)
/// alpha.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    pixels: Vec<[u8; 4]>,
}

/// `Ok` if an image of `width x height` pixels is allowed: each side in `1..=MAX_SIDE` and at most
/// [`MAX_PIXELS`] pixels.
///
/// # Errors
/// [`RenderError::InvalidInput`] stating the size and the limit it breaks.
pub fn check_size(width: u32, height: u32) -> Result<(), RenderError> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(RenderError::invalid(format!(
            "image size {width} x {height}: each side must be between 1 and {MAX_SIDE} pixels"
        )));
    }
    let pixels = width as u64 * height as u64;
    if pixels > MAX_PIXELS {
        return Err(RenderError::invalid(format!(
            "image size {width} x {height}: {pixels} pixels, above the limit of {MAX_PIXELS}"
        )));
    }
    Ok(())
}

impl Image {
    /// An image filled with one colour.
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] if a side is 0 or above [`MAX_SIDE`], or the image has more
    /// than [`MAX_PIXELS`] pixels.
    pub fn filled(width: u32, height: u32, color: [u8; 4]) -> Result<Image, RenderError> {
        check_size(width, height)?;
        Ok(Image {
            width,
            height,
            pixels: vec![color; width as usize * height as usize],
        })
    }

    /// Wrap a row-major pixel vector of length `width * height`.
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] if the size is out of range or the length does not match.
    pub fn from_pixels(
        width: u32,
        height: u32,
        pixels: Vec<[u8; 4]>,
    ) -> Result<Image, RenderError> {
        check_size(width, height)?;
        if pixels.len() != width as usize * height as usize {
            return Err(RenderError::invalid(format!(
                "{} pixels for a {width} x {height} image",
                pixels.len()
            )));
        }
        Ok(Image {
            width,
            height,
            pixels,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, row-major from the top-left, `width * height` RGBA values.
    pub fn pixels(&self) -> &[[u8; 4]] {
        &self.pixels
    }

    /// The pixel at column `x`, row `y` (row 0 at the top), or `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x < self.width && y < self.height {
            Some(self.pixels[y as usize * self.width as usize + x as usize])
        } else {
            None
        }
    }

    /// Set the pixel at `(x, y)`; does nothing outside the image.
    pub fn set(&mut self, x: u32, y: u32, color: [u8; 4]) {
        if x < self.width && y < self.height {
            self.pixels[y as usize * self.width as usize + x as usize] = color;
        }
    }

    /// Copy `other` into this image with its top-left corner at `(x, y)`, alpha-blended over what is
    /// there ("over" compositing); the parts outside are cut. Cost `O(other's pixels)`.
    pub fn draw_over(&mut self, other: &Image, x: u32, y: u32) {
        for j in 0..other.height {
            for i in 0..other.width {
                let (tx, ty) = (x as u64 + i as u64, y as u64 + j as u64);
                if tx >= self.width as u64 || ty >= self.height as u64 {
                    continue;
                }
                let src = other.pixels[j as usize * other.width as usize + i as usize];
                let k = ty as usize * self.width as usize + tx as usize;
                self.pixels[k] = over(src, self.pixels[k]);
            }
        }
    }

    /// Images side by side, left to right, top-aligned, on `background`; the result is
    /// `sum(width) x max(height)`.
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] if `images` is empty or the result is too large (see
    /// [`check_size`]).
    pub fn hstack(images: &[Image], background: [u8; 4]) -> Result<Image, RenderError> {
        if images.is_empty() {
            return Err(RenderError::invalid("no images to put side by side"));
        }
        let w: u64 = images.iter().map(|i| i.width as u64).sum();
        let h = images.iter().map(|i| i.height).max().unwrap_or(1);
        let w = u32::try_from(w).unwrap_or(u32::MAX);
        let mut out = Image::filled(w, h, background)?;
        let mut x = 0;
        for im in images {
            out.draw_over(im, x, 0);
            x += im.width;
        }
        Ok(out)
    }

    /// Images one above the other, top to bottom, left-aligned, on `background`; the result is
    /// `max(width) x sum(height)`.
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] if `images` is empty or the result is too large (see
    /// [`check_size`]).
    pub fn vstack(images: &[Image], background: [u8; 4]) -> Result<Image, RenderError> {
        if images.is_empty() {
            return Err(RenderError::invalid("no images to stack"));
        }
        let h: u64 = images.iter().map(|i| i.height as u64).sum();
        let w = images.iter().map(|i| i.width).max().unwrap_or(1);
        let h = u32::try_from(h).unwrap_or(u32::MAX);
        let mut out = Image::filled(w, h, background)?;
        let mut y = 0;
        for im in images {
            out.draw_over(im, 0, y);
            y += im.height;
        }
        Ok(out)
    }

    /// The PNG encoding (8-bit RGBA).
    ///
    /// # Errors
    /// [`RenderError::Encode`] if the encoder fails.
    pub fn to_png(&self) -> Result<Vec<u8>, RenderError> {
        use image::ImageEncoder;
        let mut out = Vec::new();
        let raw: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(
                &raw,
                self.width,
                self.height,
                image::ExtendedColorType::Rgba8,
            )
            .map_err(|e| RenderError::Encode(e.to_string()))?;
        Ok(out)
    }

    /// Decode a PNG (any bit depth or colour type the `image` crate reads) into RGBA8. The size in
    /// the header is checked (see [`check_size`]) before any pixel is decoded.
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] if the bytes are not a PNG or the image is too large.
    pub fn from_png(bytes: &[u8]) -> Result<Image, RenderError> {
        use image::ImageDecoder;
        let header = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes))
            .map_err(|e| RenderError::invalid(format!("not a readable PNG ({e})")))?;
        let (w, h) = header.dimensions();
        check_size(w, h)?;
        let im = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
            .map_err(|e| RenderError::invalid(format!("not a readable PNG ({e})")))?
            .to_rgba8();
        let (w, h) = im.dimensions();
        let pixels = im
            .as_raw()
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        Image::from_pixels(w, h, pixels)
    }

    /// Write the PNG to `path` atomically (temporary file, then rename; see
    /// [`crate::io::write_atomic`]).
    ///
    /// # Errors
    /// [`RenderError::Io`] or [`RenderError::Encode`].
    pub fn write_png(&self, path: &Path) -> Result<(), RenderError> {
        crate::io::write_atomic(path, &self.to_png()?)
    }

    /// An SVG document of `width x height` showing this image: one `<image>` element whose
    /// `href` is the PNG as a `data:image/png;base64,` URI. The picture stays a raster (enlarging
    /// it shows its pixels); the SVG is a container, e.g. for a page that only takes SVG.
    ///
    /// # Errors
    /// [`RenderError::Encode`] if PNG encoding fails.
    pub fn to_svg(&self) -> Result<String, RenderError> {
        use base64::Engine;
        let data = base64::engine::general_purpose::STANDARD.encode(self.to_png()?);
        let (w, h) = (self.width, self.height);
        Ok(format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" \
             width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n\
             <image x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" href=\"data:image/png;base64,{data}\" \
             xlink:href=\"data:image/png;base64,{data}\"/>\n</svg>\n"
        ))
    }

    /// Write the image to `path` atomically, as PNG or as SVG ([`Image::to_svg`]) by the file's
    /// extension (`.png` or `.svg`, any case).
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] for another extension (before anything is written),
    /// [`RenderError::Encode`], [`RenderError::Io`].
    pub fn write(&self, path: &Path) -> Result<(), RenderError> {
        let bytes = match crate::plot::PlotFormat::from_path(path)? {
            crate::plot::PlotFormat::Png => self.to_png()?,
            crate::plot::PlotFormat::Svg => self.to_svg()?.into_bytes(),
        };
        crate::io::write_atomic(path, &bytes)
    }

    /// Number of distinct colours (RGBA) in the image. Cost `O(pixels log pixels)`.
    pub fn distinct_colors(&self) -> usize {
        let mut v: Vec<u32> = self.pixels.iter().map(|p| u32::from_le_bytes(*p)).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    }
}

/// Porter-Duff "over" of straight-alpha RGBA colours.
pub(crate) fn over(src: [u8; 4], dst: [u8; 4]) -> [u8; 4] {
    let sa = src[3] as f64 / 255.0;
    let da = dst[3] as f64 / 255.0;
    let oa = sa + da * (1.0 - sa);
    if oa <= 0.0 {
        return [0, 0, 0, 0];
    }
    let mut out = [0u8; 4];
    for c in 0..3 {
        let v = (src[c] as f64 * sa + dst[c] as f64 * da * (1.0 - sa)) / oa;
        out[c] = v.round().clamp(0.0, 255.0) as u8;
    }
    out[3] = (oa * 255.0).round().clamp(0.0, 255.0) as u8;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_and_hstack() {
        let mut a = Image::filled(3, 2, [255, 0, 0, 255]).unwrap();
        a.set(1, 1, [0, 0, 255, 128]);
        let b = Image::from_png(&a.to_png().unwrap()).unwrap();
        assert_eq!(a, b);
        let c = Image::filled(2, 4, [0, 255, 0, 255]).unwrap();
        let s = Image::hstack(&[a, c], [255, 255, 255, 255]).unwrap();
        assert_eq!((s.width(), s.height()), (5, 4));
        assert_eq!(s.get(0, 0), Some([255, 0, 0, 255]));
        assert_eq!(s.get(0, 3), Some([255, 255, 255, 255]));
        assert_eq!(s.get(4, 3), Some([0, 255, 0, 255]));
        assert_eq!(s.get(5, 0), None);
        let v = Image::vstack(
            &[s.clone(), Image::filled(1, 1, [0, 0, 0, 255]).unwrap()],
            [9; 4],
        )
        .unwrap();
        assert_eq!((v.width(), v.height()), (5, 5));
        assert_eq!(v.get(0, 4), Some([0, 0, 0, 255]));
        assert_eq!(v.get(1, 4), Some([9; 4]));
        assert!(Image::filled(0, 3, [0; 4]).is_err());
        assert!(Image::from_pixels(2, 2, vec![[0; 4]; 3]).is_err());
        assert!(Image::from_png(b"not a png").is_err());
    }

    #[test]
    fn over_blends() {
        assert_eq!(over([0, 0, 0, 0], [10, 20, 30, 255]), [10, 20, 30, 255]);
        assert_eq!(over([10, 20, 30, 255], [0, 0, 0, 255]), [10, 20, 30, 255]);
        let m = over([255, 255, 255, 128], [0, 0, 0, 255]);
        assert!((m[0] as i32 - 128).abs() <= 1 && m[3] == 255);
    }
}
