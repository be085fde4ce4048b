//! Least-squares similarity fits between corresponding point sets.
use crate::{DAffine2, Point};

/// The rotation, uniform scale and translation (no reflection) that maps
/// `from[i]` closest to `to[i]` in the least-squares sense (Umeyama's closed
/// form in complex numbers). Falls back to a pure translation when `from` is
/// degenerate.
pub fn similarity_fit(from: &[Point], to: &[Point]) -> DAffine2 {
    let n = from.len().min(to.len());
    if n == 0 {
        return DAffine2::IDENTITY;
    }
    let mean = |p: &[Point]| p[..n].iter().copied().sum::<Point>() / n as f64;
    let (cf, ct) = (mean(from), mean(to));
    // z = Σ conj(f)·t / Σ |f|² gives the complex factor s·e^{iθ}.
    let (mut re, mut im, mut norm) = (0.0, 0.0, 0.0);
    for (f, t) in from[..n].iter().zip(&to[..n]) {
        let (f, t) = (*f - cf, *t - ct);
        re += f.x * t.x + f.y * t.y;
        im += f.x * t.y - f.y * t.x;
        norm += f.length_squared();
    }
    if norm <= f64::MIN_POSITIVE {
        return DAffine2::from_translation(ct - cf);
    }
    let (a, b) = (re / norm, im / norm);
    let linear = glam::DMat2::from_cols(Point::new(a, b), Point::new(-b, a));
    DAffine2::from_mat2_translation(linear, ct - linear * cf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_similarity() {
        let from: Vec<Point> =
            [(0.0, 0.0), (3.0, 0.0), (1.0, 2.0), (-1.0, 4.0)].iter().map(|&(x, y)| Point::new(x, y)).collect();
        let truth = DAffine2::from_scale_angle_translation(Point::splat(1.7), 0.6, Point::new(5.0, -2.0));
        let to: Vec<Point> = from.iter().map(|p| truth.transform_point2(*p)).collect();
        let fit = similarity_fit(&from, &to);
        for (f, t) in from.iter().zip(&to) {
            assert!(fit.transform_point2(*f).distance(*t) < 1e-9);
        }
    }
}
