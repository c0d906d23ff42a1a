//! Parsing of `A:B:N` speed grids.

use crate::Failure;

/// Parse `A:B:N` (rpm) into N evenly spaced speeds; `A` alone is one speed.
pub fn parse_grid(arg: &str, name: &str) -> Result<Vec<f64>, Failure> {
    let bad = |why: &str| {
        Failure::Input(format!(
            "argument `{name}`: {why} (expected A:B:N, e.g. 0:8000:81), got `{arg}`"
        ))
    };
    let parts: Vec<&str> = arg.split(':').collect();
    let num = |s: &str| -> Result<f64, Failure> {
        let v: f64 = s.trim().parse().map_err(|_| bad("not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad("not finite"))
        }
    };
    match parts.as_slice() {
        [a] => Ok(vec![num(a)?]),
        [a, b, n] => {
            let (a, b) = (num(a)?, num(b)?);
            let n: usize = n
                .trim()
                .parse()
                .map_err(|_| bad("N must be a whole number"))?;
            if n < 2 {
                return Err(bad("N must be at least 2"));
            }
            if b <= a {
                return Err(bad("B must be greater than A"));
            }
            if a < 0.0 {
                return Err(bad("speeds must be ≥ 0"));
            }
            Ok(whirl::solve::campbell::linspace(a, b, n))
        }
        _ => Err(bad("wrong number of fields")),
    }
}
