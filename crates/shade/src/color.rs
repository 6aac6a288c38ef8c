//! Colors given by a user (`--ambient`, `--background`, Python's
//! `ambient=`): linear RGB, each channel finite and ≥ 0.
use glam::Vec3;

/// Checks three channels; the error names the bad one.
pub fn check_color(rgb: [f32; 3]) -> Result<Vec3, String> {
    for c in rgb {
        if !c.is_finite() || c < 0.0 {
            return Err(format!("{c:?} must be a finite number ≥ 0"));
        }
    }
    Ok(Vec3::from_array(rgb))
}

/// "r,g,b" with three finite, non-negative numbers.
pub fn parse_color(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [r, g, b] = parts.as_slice() else {
        return Err(format!("expected three numbers r,g,b, got {s:?}"));
    };
    let mut rgb = [0.0f32; 3];
    for (out, part) in rgb.iter_mut().zip([r, g, b]) {
        *out = part.parse::<f32>().map_err(|_| format!("{part:?} is not a number (expected r,g,b)"))?;
        if !out.is_finite() || *out < 0.0 {
            return Err(format!("{part:?} must be a finite number ≥ 0"));
        }
    }
    Ok(Vec3::from_array(rgb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colors() {
        assert_eq!(parse_color("1,0.5, 0").unwrap(), Vec3::new(1.0, 0.5, 0.0));
        assert!(parse_color("red").is_err());
        assert!(parse_color("1,2").is_err());
        assert!(parse_color("1,2,3,4").is_err());
        assert!(parse_color("1,-2,3").is_err());
        assert!(parse_color("1,nan,3").is_err());
        assert!(parse_color("1,inf,3").is_err());
        assert_eq!(check_color([0.0, 1.5, 2.0]).unwrap(), Vec3::new(0.0, 1.5, 2.0));
        assert!(check_color([0.0, -1.0, 2.0]).is_err());
        assert!(check_color([f32::NAN, 1.0, 2.0]).is_err());
    }
}
