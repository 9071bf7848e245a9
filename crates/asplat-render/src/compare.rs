//! Image metrics: PSNR, SSIM (Wang et al. 2004) and the hole fraction.
//!
//! * PSNR over the three 8-bit channels of every pixel;
//! * SSIM on luminance (Y = 0.299 R + 0.587 G + 0.114 B) with an 11 × 11
//!   Gaussian window (σ = 1.5), C1 = (0.01 L)², C2 = (0.03 L)², L = 255,
//!   averaged over the window positions that fit in the image;
//! * hole fraction: pixels that are surface in the reference A but
//!   background (0, 0, 0) in B, over A's surface pixels;
//! * excess fraction, the converse: B's surface where A is background,
//!   over A's surface pixels (a surface standing past the reference's
//!   silhouette or across its holes);
//! * silhouette share: the part of the squared error that lies on the
//!   pixels where exactly one image is background (the outline and the
//!   holes, against the shading of the surface both show): where a PSNR
//!   is lost.

/// The figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Peak signal-to-noise ratio in dB (∞ for identical images).
    pub psnr: f64,
    /// Mean structural similarity.
    pub ssim: f64,
    /// B's holes where A has surface, as a share of A's surface pixels.
    pub hole_fraction: f64,
    /// A's surface pixels.
    pub reference_pixels: usize,
    /// B's surface where A is background, as a share of A's surface pixels.
    pub excess_fraction: f64,
    /// The share of the squared error on the pixels where exactly one of
    /// A and B is background (0 for identical images).
    pub silhouette_share: f64,
}

/// Two images that cannot be compared: their byte counts differ from
/// width × height × 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("images of {a} and {b} bytes cannot be compared as {width}x{height} RGB")]
pub struct SizeMismatch {
    /// bytes of the reference
    pub a: usize,
    /// bytes of the other
    pub b: usize,
    /// width asked for
    pub width: usize,
    /// height asked for
    pub height: usize,
}

/// Compares two RGB8 images of the same size (`a` the reference).
pub fn compare(
    a: &[u8],
    b: &[u8],
    width: usize,
    height: usize,
) -> Result<Comparison, SizeMismatch> {
    if a.len() != 3 * width * height || b.len() != a.len() {
        return Err(SizeMismatch {
            a: a.len(),
            b: b.len(),
            width,
            height,
        });
    }
    // one pass over the pixels: the squared error (all of it, and the
    // part where exactly one image is background), and the counts of
    // A's surface, B's holes in it and B's surface past it
    let (mut surf, mut holes, mut excess) = (0usize, 0usize, 0usize);
    let (mut se, mut edge_se) = (0.0, 0.0);
    for (pa, pb) in a.chunks_exact(3).zip(b.chunks_exact(3)) {
        let e: f64 = pa
            .iter()
            .zip(pb)
            .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
            .sum();
        se += e;
        let (fa, fb) = (pa != [0, 0, 0], pb != [0, 0, 0]);
        surf += fa as usize;
        holes += (fa && !fb) as usize;
        excess += (!fa && fb) as usize;
        if fa != fb {
            edge_se += e;
        }
    }
    let mse = se / a.len() as f64;
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    };
    let lum = |img: &[u8]| -> Vec<f64> {
        img.chunks_exact(3)
            .map(|p| 0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64)
            .collect()
    };
    let (la, lb) = (lum(a), lum(b));
    let ssim = ssim(&la, &lb, width, height);
    let share = |k: usize| {
        if surf > 0 {
            k as f64 / surf as f64
        } else {
            0.0
        }
    };
    Ok(Comparison {
        psnr,
        ssim,
        hole_fraction: share(holes),
        reference_pixels: surf,
        excess_fraction: share(excess),
        silhouette_share: if se > 0.0 { edge_se / se } else { 0.0 },
    })
}

fn ssim(a: &[f64], b: &[f64], w: usize, h: usize) -> f64 {
    const R: usize = 5;
    let sigma = 1.5f64;
    let mut g = [0.0f64; 2 * R + 1];
    for (i, gi) in g.iter_mut().enumerate() {
        let d = i as f64 - R as f64;
        *gi = (-d * d / (2.0 * sigma * sigma)).exp();
    }
    let s: f64 = g.iter().sum();
    for gi in &mut g {
        *gi /= s;
    }
    if w < 2 * R + 1 || h < 2 * R + 1 {
        return if a == b { 1.0 } else { 0.0 };
    }
    // separable blur over the valid region only
    let blur = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let ww = w - 2 * R;
        let mut tmp = vec![0.0; ww * h];
        for y in 0..h {
            for x in 0..ww {
                let mut acc = 0.0;
                for k in 0..=2 * R {
                    acc += g[k] * f(y * w + x + k);
                }
                tmp[y * ww + x] = acc;
            }
        }
        let mut out = vec![0.0; ww * (h - 2 * R)];
        for y in 0..h - 2 * R {
            for x in 0..ww {
                let mut acc = 0.0;
                for k in 0..=2 * R {
                    acc += g[k] * tmp[(y + k) * ww + x];
                }
                out[y * ww + x] = acc;
            }
        }
        out
    };
    let ma = blur(&|i| a[i]);
    let mb = blur(&|i| b[i]);
    let saa = blur(&|i| a[i] * a[i]);
    let sbb = blur(&|i| b[i] * b[i]);
    let sab = blur(&|i| a[i] * b[i]);
    let (c1, c2) = ((0.01f64 * 255.0).powi(2), (0.03f64 * 255.0).powi(2));
    let mut total = 0.0;
    for i in 0..ma.len() {
        let (mx, my) = (ma[i], mb[i]);
        let vx = saa[i] - mx * mx;
        let vy = sbb[i] - my * my;
        let cxy = sab[i] - mx * my;
        total +=
            ((2.0 * mx * my + c1) * (2.0 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
    }
    total / ma.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_are_perfect_and_holes_are_counted() {
        let (w, h) = (32, 24);
        let a: Vec<u8> = (0..w * h * 3).map(|i| ((i * 37) % 251) as u8 | 1).collect();
        let c = compare(&a, &a, w, h).unwrap();
        assert!(c.psnr.is_infinite() && (c.ssim - 1.0).abs() < 1e-12 && c.hole_fraction == 0.0);
        let mut b = a.clone();
        for p in 0..10 {
            b[3 * p..3 * p + 3].copy_from_slice(&[0, 0, 0]);
        }
        let c = compare(&a, &b, w, h).unwrap();
        assert!((c.hole_fraction - 10.0 / (w * h) as f64).abs() < 1e-12);
        assert!(c.psnr < 40.0 && c.ssim < 1.0);
        // every error lies on those ten pixels, none of them excess
        assert_eq!((c.silhouette_share, c.excess_fraction), (1.0, 0.0));
        // the converse: B covers ten of A's background pixels
        let c = compare(&b, &a, w, h).unwrap();
        assert_eq!(c.hole_fraction, 0.0);
        assert!((c.excess_fraction - 10.0 / (w * h - 10) as f64).abs() < 1e-12);
        assert_eq!(c.silhouette_share, 1.0);
        // an error on the shading alone has no share at the silhouette
        let mut e = a.clone();
        e[0] ^= 2;
        let c = compare(&a, &e, w, h).unwrap();
        assert_eq!((c.silhouette_share, c.excess_fraction), (0.0, 0.0));
        // a uniform error of one level: 10 log10(255²) = 48.13 dB
        let d: Vec<u8> = a.iter().map(|x| x - 1).collect();
        assert!((compare(&a, &d, w, h).unwrap().psnr - 48.1308).abs() < 1e-3);
    }
}

#[cfg(test)]
mod size_tests {
    #[test]
    fn mismatched_sizes_are_an_error() {
        let a = vec![1u8; 3 * 4 * 4];
        let e = super::compare(&a, &a[..30], 4, 4).unwrap_err();
        assert_eq!((e.a, e.b), (48, 30));
        assert!(super::compare(&a, &a, 4, 5).is_err());
    }
}
