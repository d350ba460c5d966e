//! What a sweep varies: axes given as `KEY=SPEC` on the command line, and the grid of their
//! combinations. A key is a dotted path into the scenario file (`controller.funnel_x.steady`,
//! `run.period_s`); a spec is a linear range `a:b:n`, a log-spaced range `a:b:n:log`, or a list
//! `v1,v2,…`.

use serde::{Deserialize, Serialize};

/// Most points one axis may have (a typo such as `0:1:10000` should not start a day of runs).
pub const MAX_AXIS_POINTS: usize = 1000;
/// Most points a whole grid may have.
pub const MAX_GRID_POINTS: usize = 100_000;

/// One swept key and its values, in sweep order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Dotted path into the scenario file.
    pub key: String,
    /// Values, in the order given or generated.
    pub values: Vec<f64>,
    /// Whether the values were generated log-spaced (the plots then use a log scale).
    pub log: bool,
}

/// Why an axis was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AxisError {
    /// No `=` between key and spec.
    #[error("--set {0:?}: expected KEY=SPEC (e.g. controller.funnel_x.steady=0.01:0.5:15:log)")]
    NoEquals(String),
    /// The key is empty or has an empty part.
    #[error("--set {0:?}: the key must be a dotted path such as controller.funnel_x.steady")]
    BadKey(String),
    /// A value is not a finite number.
    #[error("--set {key}: {value:?} is not a finite number")]
    NotANumber {
        /// The key.
        key: String,
        /// The text given.
        value: String,
    },
    /// A range has the wrong shape.
    #[error(
        "--set {key}: {spec:?} is not a range; allowed: a:b:n (linear), a:b:n:log (log-spaced, a and b > 0) or v1,v2,…"
    )]
    BadRange {
        /// The key.
        key: String,
        /// The spec given.
        spec: String,
    },
    /// Too few or too many points.
    #[error("--set {key}: {n} points; allowed 1 to {MAX_AXIS_POINTS} per axis")]
    PointCount {
        /// The key.
        key: String,
        /// The count asked for.
        n: usize,
    },
    /// The same key twice.
    #[error("--set {0}: the key is swept twice")]
    Repeated(String),
    /// The grid is too large.
    #[error("the grid has {0} points; allowed at most {MAX_GRID_POINTS}")]
    GridTooLarge(usize),
    /// No axis at all.
    #[error("nothing to sweep: give at least one --set KEY=SPEC")]
    Empty,
}

impl Axis {
    /// Parses `KEY=SPEC`.
    pub fn parse(arg: &str) -> Result<Self, AxisError> {
        let (key, spec) = arg.split_once('=').ok_or_else(|| AxisError::NoEquals(arg.to_owned()))?;
        let key = key.trim().to_owned();
        if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
            return Err(AxisError::BadKey(arg.to_owned()));
        }
        let number = |text: &str| -> Result<f64, AxisError> {
            text.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| AxisError::NotANumber { key: key.clone(), value: text.trim().to_owned() })
        };
        let bad_range = || AxisError::BadRange { key: key.clone(), spec: spec.to_owned() };
        let (values, log) = if spec.contains(':') {
            let parts: Vec<&str> = spec.split(':').collect();
            let log = match parts.get(3).map(|s| s.trim()) {
                None if parts.len() == 3 => false,
                Some("log") if parts.len() == 4 => true,
                _ => return Err(bad_range()),
            };
            let (a, b) = (number(parts[0])?, number(parts[1])?);
            let n: usize = parts[2].trim().parse().map_err(|_| bad_range())?;
            if !(1..=MAX_AXIS_POINTS).contains(&n) {
                return Err(AxisError::PointCount { key, n });
            }
            if log && !(a > 0.0 && b > 0.0) {
                return Err(bad_range());
            }
            (spaced(a, b, n, log), log)
        } else {
            let values = spec.split(',').map(number).collect::<Result<Vec<f64>, _>>()?;
            if values.len() > MAX_AXIS_POINTS {
                return Err(AxisError::PointCount { key, n: values.len() });
            }
            (values, false)
        };
        Ok(Self { key, values, log })
    }
}

/// `n` values from `a` to `b`, ends included, evenly spaced (on a log scale if `log`). The ends
/// are exactly `a` and `b`, so that a point can be given again on the command line.
fn spaced(a: f64, b: f64, n: usize, log: bool) -> Vec<f64> {
    if n == 1 {
        return vec![a];
    }
    (0..n)
        .map(|i| match i {
            0 => a,
            i if i == n - 1 => b,
            i => {
                let f = i as f64 / (n - 1) as f64;
                if log { (a.ln() + f * (b.ln() - a.ln())).exp() } else { a + f * (b - a) }
            }
        })
        .collect()
}

/// The grid: every combination of the axes' values, the first axis varying slowest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The axes, in the order given.
    pub axes: Vec<Axis>,
}

impl Grid {
    /// Checks the axes (at least one, no key twice, not too many points).
    pub fn new(axes: Vec<Axis>) -> Result<Self, AxisError> {
        if axes.is_empty() {
            return Err(AxisError::Empty);
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.key == a.key) {
                return Err(AxisError::Repeated(a.key.clone()));
            }
        }
        let total = axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
        match total {
            Some(n) if n <= MAX_GRID_POINTS => Ok(Self { axes }),
            Some(n) => Err(AxisError::GridTooLarge(n)),
            None => Err(AxisError::GridTooLarge(usize::MAX)),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the grid has no point (an axis with no value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The axis indices of point `index` (first axis slowest).
    pub fn indices(&self, mut index: usize) -> Vec<usize> {
        let mut out = vec![0; self.axes.len()];
        for (slot, axis) in out.iter_mut().zip(&self.axes).rev() {
            *slot = index % axis.values.len();
            index /= axis.values.len();
        }
        out
    }

    /// The values of point `index`, one per axis.
    pub fn values(&self, index: usize) -> Vec<f64> {
        self.indices(index).iter().zip(&self.axes).map(|(i, a)| a.values[*i]).collect()
    }

    /// The name of point `index`: `p0001`, `p0002`, … (1-based, zero-padded to the grid's size,
    /// so that the names sort in sweep order and match a Slurm array index).
    pub fn point_name(&self, index: usize) -> String {
        let width = self.len().to_string().len().max(4);
        format!("p{:0width$}", index + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_log_and_list_specs_parse_with_exact_ends() {
        let a = Axis::parse("run.period_s=1e-5:1e-3:3:log").unwrap();
        assert_eq!(a.key, "run.period_s");
        assert_eq!(a.values[0], 1e-5);
        assert_eq!(a.values[2], 1e-3);
        assert!((a.values[1] - 1e-4).abs() < 1e-15);
        assert!(a.log);
        let b = Axis::parse("controller.k=1:2:3").unwrap();
        assert_eq!(b.values, vec![1.0, 1.5, 2.0]);
        let c = Axis::parse("x.y = 0.5, 2").unwrap();
        assert_eq!((c.key.as_str(), c.values.clone()), ("x.y", vec![0.5, 2.0]));
    }

    #[test]
    fn bad_specs_say_what_is_allowed() {
        assert!(matches!(Axis::parse("a.b"), Err(AxisError::NoEquals(_))));
        assert!(matches!(Axis::parse("a..b=1"), Err(AxisError::BadKey(_))));
        assert!(matches!(Axis::parse("a=1:NaN:3"), Err(AxisError::NotANumber { .. })));
        assert!(matches!(Axis::parse("a=0:1:3:log"), Err(AxisError::BadRange { .. })));
        assert!(matches!(Axis::parse("a=0:1:0"), Err(AxisError::PointCount { n: 0, .. })));
        assert!(matches!(Axis::parse("a=0:1"), Err(AxisError::BadRange { .. })));
        let e = Axis::parse("a=0:1:3:lin").unwrap_err().to_string();
        assert!(e.contains("a:b:n:log"), "{e}");
    }

    #[test]
    fn the_grid_runs_the_first_axis_slowest() {
        let g = Grid::new(vec![Axis::parse("a=1,2").unwrap(), Axis::parse("b=10,20,30").unwrap()]).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g.values(0), vec![1.0, 10.0]);
        assert_eq!(g.values(2), vec![1.0, 30.0]);
        assert_eq!(g.values(3), vec![2.0, 10.0]);
        assert_eq!(g.point_name(5), "p0006");
        assert!(matches!(
            Grid::new(vec![Axis::parse("a=1").unwrap(), Axis::parse("a=2").unwrap()]),
            Err(AxisError::Repeated(_))
        ));
        assert!(matches!(Grid::new(vec![]), Err(AxisError::Empty)));
    }
}
