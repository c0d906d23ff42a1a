//! Sweeps: many transient runs of one model with numeric fields changed by
//! dotted paths ([`path`]), each reduced to a steady-state record
//! ([`extract`]). Cases are independent (run in parallel with rayon, each on
//! one thread: results do not depend on the thread count) or continued
//! along the first parameter (each case starts from the previous case's
//! final state: sweep up / down, to follow a branch through a jump).
//!
//! The store (Parquet chunks, resume, shards) lives in `whirl-io`; this
//! module only computes.
//!
//! ```
//! use whirl::sweep::{self, Mode, Param, Revolutions, Sweep};
//! // a Jeffcott rotor (lumped body, ω_n = 100 rad/s, ζ = 0.05) at three
//! // speeds; each case reduced to its steady orbit
//! let src = r#"
//! [meta]
//! name = "jeffcott"
//! [[body]]
//! name = "disc"
//! mass = 10.0
//! ky = 1e5
//! kz = 1e5
//! cy = 100.0
//! cz = 100.0
//! [[unbalance]]
//! body = "disc"
//! magnitude = 1e-3
//! [speed]
//! rad_s = 50.0
//! [solver]
//! method = "rk4"
//! dt = 1e-3
//! t_end = 1.0
//! [[probe]]
//! body = "disc"
//! direction = "y"
//! [[probe]]
//! body = "disc"
//! direction = "z"
//! "#;
//! let base = whirl::model::Model::from_toml_str(src, "jeffcott.toml").unwrap();
//! let sweep = Sweep {
//!     params: vec![Param::parse("speed.rad_s=50:150:3").unwrap()],
//!     mode: Mode::Independent,
//!     // 40 revolutions discarded: the transient (decay time 0.2 s) is gone
//!     revolutions: Some(Revolutions { discard: 40.0, record: 5.0, steps_per_rev: Some(100.0) }),
//!     listed: false,
//!     keep_series: false,
//! };
//! let schema = sweep::schema(&base).unwrap();
//! let cases = sweep.cases();
//! let rows = sweep::run(&sweep, &base, &schema, &cases, &|_| {}, None);
//! assert_eq!(rows.len(), 3);
//! let col = schema.numbers.iter().position(|n| n == "orbit.max_radius").unwrap();
//! for (row, w) in rows.iter().zip([50.0f64, 100.0, 150.0]) {
//!     assert_eq!(row.status, "completed");
//!     // the steady circular orbit m e Ω²/|k − mΩ² + icΩ|; 1e-3 bounds
//!     // RK4's error at 100 steps per revolution ((Ωh)⁴ ~ 2e-5)
//!     let exact = 1e-3 * w * w / ((1e5 - 10.0 * w * w).powi(2) + (100.0 * w).powi(2)).sqrt();
//!     let r = row.values.numbers[col];
//!     assert!((r - exact).abs() < 1e-3 * exact, "{w} rad/s: {r} vs {exact}");
//! }
//! ```

pub mod extract;

use crate::model::Model;
use crate::solve::problem::TransientProblem;
use crate::solve::transient::RunStatus;
use crate::InputError;
pub use extract::{Extracted, Schema};
use rayon::prelude::*;

/// One swept field and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Dotted path (docs/model-file.md names, e.g. `speed.rpm`).
    pub path: String,
    /// Values, in sweep order.
    pub values: Vec<f64>,
}

impl Param {
    /// Parse `PATH=A:B:N` (N values from A to B, ends included),
    /// `PATH=v1,v2,…` or `PATH=v`.
    pub fn parse(arg: &str) -> Result<Param, String> {
        let (path, spec) = arg
            .split_once('=')
            .ok_or_else(|| format!("`{arg}`: write PATH=A:B:N, PATH=v1,v2,… or PATH=v"))?;
        let path = path.trim().to_string();
        let num = |s: &str| -> Result<f64, String> {
            let v: f64 = s
                .trim()
                .parse()
                .map_err(|_| format!("`{arg}`: `{s}` is not a number"))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!("`{arg}`: `{s}` is not finite"))
            }
        };
        let values = match spec.split(':').collect::<Vec<_>>().as_slice() {
            [a, b, n] => {
                let (a, b) = (num(a)?, num(b)?);
                let n: usize =
                    n.trim().parse().ok().filter(|&n| n >= 1).ok_or_else(|| {
                        format!("`{arg}`: the count `{n}` must be an integer ≥ 1")
                    })?;
                if n == 1 {
                    if a != b {
                        return Err(format!("`{arg}`: one value cannot span {a} to {b}"));
                    }
                    vec![a]
                } else {
                    (0..n)
                        .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
                        .collect()
                }
            }
            [list] => list.split(',').map(num).collect::<Result<_, _>>()?,
            _ => return Err(format!("`{arg}`: write PATH=A:B:N, PATH=v1,v2,… or PATH=v")),
        };
        Ok(Param { path, values })
    }
}

/// Direction of a continued sweep along the first parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// The first parameter's values in the given order.
    Up,
    /// In reverse order.
    Down,
}

impl Direction {
    /// `up` / `down`.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// How cases start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Each case from the model's own initial state.
    Independent,
    /// Along the first parameter, each case from the previous case's final
    /// state; the directions given are run one after the other (case ids of
    /// the second follow the first's).
    Continued {
        /// Sweep up.
        up: bool,
        /// Sweep down.
        down: bool,
    },
}

impl Mode {
    /// `None` → independent; `up`, `down`, `both` → continued.
    pub fn parse(s: Option<&str>) -> Result<Mode, String> {
        Ok(match s {
            None => Mode::Independent,
            Some("up") => Mode::Continued {
                up: true,
                down: false,
            },
            Some("down") => Mode::Continued {
                up: false,
                down: true,
            },
            Some("both") => Mode::Continued {
                up: true,
                down: true,
            },
            Some(x) => return Err(format!("`{x}`: one of up, down, both")),
        })
    }
}

/// The steady-state window of each case, in revolutions of the (constant)
/// running speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Revolutions {
    /// Discarded from the start.
    pub discard: f64,
    /// Recorded after them.
    pub record: f64,
    /// Fixed-step methods: steps per revolution (dt = revolution / n) when
    /// given; else the model's `solver.dt`.
    pub steps_per_rev: Option<f64>,
}

/// A whole sweep: the grid (first parameter fastest), mode and window.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Swept fields.
    pub params: Vec<Param>,
    /// Independent or continued.
    pub mode: Mode,
    /// Window; None keeps the model's own `solver.t_end` / `record_from`.
    pub revolutions: Option<Revolutions>,
    /// A list of cases instead of a grid: case k takes value k of every
    /// parameter (all parameters have the same number of values; e.g. the
    /// rows of a CSV file). Independent mode only.
    pub listed: bool,
    /// Keep each case's recorded time series in its result
    /// ([`CaseResult::series`]), for stores that write them.
    pub keep_series: bool,
}

/// One case: its id, parameter values and, in a continued sweep, its
/// direction and line (cases of one line run in order).
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// 0-based id, stable for a given sweep definition.
    pub id: usize,
    /// One value per parameter.
    pub values: Vec<f64>,
    /// Continued sweeps: the direction.
    pub direction: Option<Direction>,
    /// Continued sweeps: the line (cases sharing every parameter but the
    /// first, and the direction); independent sweeps: the id.
    pub line: usize,
}

impl Sweep {
    /// Every case, in id order.
    pub fn cases(&self) -> Vec<Case> {
        if self.listed {
            let n = self.params.first().map_or(0, |p| p.values.len());
            return (0..n)
                .map(|id| Case {
                    id,
                    values: self.params.iter().map(|p| p.values[id]).collect(),
                    direction: None,
                    line: id,
                })
                .collect();
        }
        let dims: Vec<usize> = self.params.iter().map(|p| p.values.len()).collect();
        let total: usize = dims.iter().product();
        let grid = |flat: usize| -> Vec<usize> {
            let mut rest = flat;
            dims.iter()
                .map(|&d| {
                    let i = rest % d;
                    rest /= d;
                    i
                })
                .collect()
        };
        let values = |idx: &[usize]| -> Vec<f64> {
            idx.iter()
                .zip(&self.params)
                .map(|(&i, p)| p.values[i])
                .collect()
        };
        match self.mode {
            Mode::Independent => (0..total)
                .map(|id| Case {
                    id,
                    values: values(&grid(id)),
                    direction: None,
                    line: id,
                })
                .collect(),
            Mode::Continued { up, down } => {
                let n0 = dims.first().copied().unwrap_or(1);
                let lines = total / n0.max(1);
                let mut out = Vec::with_capacity(total * 2);
                let mut dirs = Vec::new();
                if up {
                    dirs.push(Direction::Up);
                }
                if down {
                    dirs.push(Direction::Down);
                }
                for (d, &dir) in dirs.iter().enumerate() {
                    for l in 0..lines {
                        for k in 0..n0 {
                            let i0 = if dir == Direction::Up { k } else { n0 - 1 - k };
                            let idx = grid(i0 + n0 * l);
                            out.push(Case {
                                id: out.len(),
                                values: values(&idx),
                                direction: Some(dir),
                                line: d * lines + l,
                            });
                        }
                    }
                }
                out
            }
        }
    }

    /// The model of a case: the parameters set, and the window applied
    /// (t_end and record_from from the revolutions at the constant speed).
    pub fn case_model(&self, base: &Model, case: &Case) -> Result<Model, InputError> {
        let mut m = base.clone();
        for (p, &v) in self.params.iter().zip(&case.values) {
            m = crate::model::path::set_number(&m, &p.path, v)?;
        }
        if let Some(w) = self.revolutions {
            let rpm = m
                .speed
                .as_ref()
                .and_then(|s| s.constant_rpm())
                .ok_or_else(|| {
                    InputError::field(
                        "speed.rpm",
                        "a window in revolutions needs a constant speed `speed.rpm`",
                    )
                })?;
            if rpm == 0.0 {
                return Err(InputError::field(
                    "speed.rpm",
                    "a window in revolutions needs a speed ≠ 0",
                ));
            }
            let rev = 60.0 / rpm.abs();
            let s = m.solver.as_mut().ok_or_else(|| {
                InputError::field(
                    "solver",
                    "a sweep runs transients: the model needs [solver]",
                )
            })?;
            s.t_end = (w.discard + w.record) * rev;
            s.record_from = w.discard * rev;
            if let (Some(n), Some(_)) = (w.steps_per_rev, s.dt) {
                s.dt = Some(rev / n);
            }
            // the adaptive method records on a uniform grid (the extraction's
            // spectra, means and Poincaré sections need one): `steps_per_rev`
            // samples per revolution, else 100 unless the model sets its own
            if s.method == crate::model::Method::Dopri5 {
                match (w.steps_per_rev, s.output_dt) {
                    (Some(n), _) => s.output_dt = Some(rev / n),
                    (None, None) => s.output_dt = Some(rev / 100.0),
                    (None, Some(_)) => {}
                }
            }
            m.validate()?;
        }
        Ok(m)
    }
}

/// The outcome of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// `completed`, `diverged`, `interrupted` or `failed` (bad parameter).
    pub status: String,
    /// Diagnosis or error, empty when completed.
    pub error: String,
    /// Extracted values (empty values when the run did not complete).
    pub values: Extracted,
    /// Steps taken.
    pub steps: usize,
    /// With `Sweep::keep_series`: the recorded times and (name, values) of
    /// every channel.
    pub series: Option<Series>,
}

/// A case's recorded time series: times, and (channel name, values).
pub type Series = (Vec<f64>, Vec<(String, Vec<f64>)>);

/// Final state (u, v) of a run, to continue from.
type State = (Vec<f64>, Vec<f64>);

/// A flag that stops a sweep: running cases end as `interrupted`, cases not
/// started are not run.
pub type Cancel = std::sync::Arc<std::sync::atomic::AtomicBool>;

/// Run one case, from `start` if given (a continued sweep's previous final
/// state; ignored if its size differs from this case's system).
pub fn run_case(
    sweep: &Sweep,
    base: &Model,
    schema: &Schema,
    case: &Case,
    start: Option<&State>,
    cancel: Option<&Cancel>,
) -> (CaseResult, Option<State>) {
    let fail = |status: &str, error: String| CaseResult {
        case: case.clone(),
        status: status.into(),
        error,
        values: schema.empty(),
        steps: 0,
        series: None,
    };
    let model = match sweep.case_model(base, case) {
        Ok(m) => m,
        Err(e) => return (fail("failed", e.to_string()), None),
    };
    let sys = match crate::build_system(&model) {
        Ok(s) => s,
        Err(e) => return (fail("failed", e.to_string()), None),
    };
    let mut run = match TransientProblem::from_model(&model, &sys) {
        Ok(r) => r,
        Err(e) => return (fail("failed", e.to_string()), None),
    };
    if let Some((u, v)) = start {
        if u.len() == sys.n() {
            run.initial = Some((u.clone(), v.clone()));
        }
    }
    if let Some(c) = cancel {
        run.set_control(crate::solve::problem::Control {
            cancel: Some(c.clone()),
            progress: None,
        });
    }
    let r = match run.run(&sys) {
        Ok(r) => r,
        Err(e) => return (fail("failed", e.to_string()), None),
    };
    let status = r.status.as_str().to_string();
    let values = if r.status == RunStatus::Completed {
        schema.extract(&model, &r)
    } else {
        schema.empty()
    };
    let end = (r.status == RunStatus::Completed)
        .then(|| (r.final_state.0.clone(), r.final_state.1.clone()));
    (
        CaseResult {
            case: case.clone(),
            status,
            error: r.diagnosis.clone().unwrap_or_default(),
            values,
            steps: r.steps,
            series: (sweep.keep_series && r.status == RunStatus::Completed).then(|| {
                (
                    r.t.clone(),
                    r.channels
                        .iter()
                        .map(|(p, x)| (p.name.clone(), x.clone()))
                        .collect(),
                )
            }),
        },
        end,
    )
}

/// The schema of a sweep over `base` (from the base model's run set-up).
pub fn schema(base: &Model) -> Result<Schema, crate::SolveError> {
    let sys = crate::build_system(base)?;
    let run = TransientProblem::from_model(base, &sys)?;
    Ok(Schema::new(base, &sys, &run.probes))
}

/// Run `cases` (a subset of `sweep.cases()`, e.g. those not yet stored),
/// grouped by line: lines in parallel, the cases of a line in order (a
/// continued sweep carries the state along it; an independent sweep has one
/// case per line). `done(result)` is called as each case finishes, from the
/// worker threads. Results come back in case order; after `cancel` is set,
/// only the cases already finished or interrupted.
pub fn run(
    sweep: &Sweep,
    base: &Model,
    schema: &Schema,
    cases: &[Case],
    done: &(dyn Fn(&CaseResult) + Sync),
    cancel: Option<&Cancel>,
) -> Vec<CaseResult> {
    let stopped = || cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
    let mut lines: Vec<Vec<&Case>> = Vec::new();
    for c in cases {
        match lines.last_mut() {
            Some(l) if l[0].line == c.line => l.push(c),
            _ => lines.push(vec![c]),
        }
    }
    let mut out: Vec<CaseResult> = lines
        .par_iter()
        .flat_map_iter(|line| {
            let mut state: Option<State> = None;
            let mut res = Vec::with_capacity(line.len());
            for c in line {
                if stopped() {
                    break;
                }
                let (r, end) = run_case(sweep, base, schema, c, state.as_ref(), cancel);
                if r.status == "interrupted" {
                    // not a result: the case runs again next time
                    break;
                }
                done(&r);
                state = end;
                res.push(r);
            }
            res
        })
        .collect();
    out.sort_by_key(|r| r.case.id);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_specs() {
        let p = Param::parse("speed.rpm=1000:2000:5").unwrap();
        assert_eq!(p.path, "speed.rpm");
        assert_eq!(p.values, vec![1000.0, 1250.0, 1500.0, 1750.0, 2000.0]);
        assert_eq!(
            Param::parse("contact[0].clearance=1e-4,2e-4")
                .unwrap()
                .values,
            vec![1e-4, 2e-4]
        );
        assert_eq!(Param::parse("a=3").unwrap().values, vec![3.0]);
        for bad in [
            "speed.rpm",
            "a=1:2:0",
            "a=1:2:x",
            "a=1:2",
            "a=nan",
            "a=1:2:1",
        ] {
            assert!(Param::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn grid_ids_run_first_parameter_fastest_and_continued_lines_reverse() {
        let sweep = |mode| Sweep {
            params: vec![
                Param {
                    path: "a".into(),
                    values: vec![1.0, 2.0, 3.0],
                },
                Param {
                    path: "b".into(),
                    values: vec![10.0, 20.0],
                },
            ],
            mode,
            revolutions: None,
            listed: false,
            keep_series: false,
        };
        let ind = sweep(Mode::Independent).cases();
        assert_eq!(ind.len(), 6);
        assert_eq!(ind[1].values, vec![2.0, 10.0]);
        assert_eq!(ind[3].values, vec![1.0, 20.0]);
        let both = sweep(Mode::Continued {
            up: true,
            down: true,
        })
        .cases();
        assert_eq!(both.len(), 12);
        // up: line 0 = b 10, a 1 2 3; line 1 = b 20
        assert_eq!(both[2].values, vec![3.0, 10.0]);
        assert_eq!(both[3].line, 1);
        // down after up, the first parameter reversed
        assert_eq!(both[6].values, vec![3.0, 10.0]);
        assert_eq!(both[6].direction, Some(Direction::Down));
        assert_eq!(both[8].values, vec![1.0, 10.0]);
        assert!(both.iter().enumerate().all(|(i, c)| c.id == i));
    }
}
