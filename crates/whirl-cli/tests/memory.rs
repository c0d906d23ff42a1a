//! Memory budget up front (issue 22): the library calls behind `whirl check`,
//! `modal`, `campbell` and the set-up of `simulate` (everything before the
//! first time step, and that step) stay within a documented peak of live
//! heap bytes on every shipped example (`examples/**/*.toml`).
//!
//! A global allocator counts the live bytes of the whole process (all
//! threads: Campbell's speeds run on rayon) and their peak; the tests take
//! one lock so that only one measurement runs at a time. An allocation that
//! would take the live total beyond [`HARD_CAP`] is refused (the process
//! then aborts with "memory allocation … failed") after printing what was
//! being measured — so an up-front reservation of t_end/dt rows (the
//! recorder's old defect: `t_end = 1e12` aborted before the first step)
//! fails here loudly instead of swapping.
//!
//! The budgets ([`BUDGETS`]) are about 2–4× the peaks measured on this
//! build (see docs/model-file.md, "Bad input and resource limits"):
//! `simulate` is measured with its cancel flag already set, so the
//! integrator allocates its state and recorder, takes one step and stops.
//! Run with `--nocapture` to see the table of peaks.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Live bytes beyond which an allocation is refused.
const HARD_CAP: usize = 4 << 30;

const MIB: usize = 1 << 20;

/// Peak live heap bytes allowed per command (above what was live before).
const BUDGETS: &[(&str, usize)] = &[
    ("check", 64 * MIB),
    ("modal", 64 * MIB),
    ("campbell", 128 * MIB),
    ("simulate", 128 * MIB),
];

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static REFUSED: AtomicBool = AtomicBool::new(false);
/// What is being measured, for the message of a refused allocation
/// (written outside the allocator; read with `try_lock`, which does not
/// allocate).
static LABEL: Mutex<[u8; 200]> = Mutex::new([0; 200]);

struct Peak;

impl Peak {
    fn grow(&self, by: usize) -> bool {
        let now = LIVE.fetch_add(by, Ordering::Relaxed) + by;
        if now > HARD_CAP {
            LIVE.fetch_sub(by, Ordering::Relaxed);
            if !REFUSED.swap(true, Ordering::Relaxed) {
                let mut e = std::io::stderr();
                let _ = e.write_all(b"memory test: allocation refused, over the hard cap of 4 GiB, while measuring ");
                if let Ok(l) = LABEL.try_lock() {
                    let n = l.iter().position(|&b| b == 0).unwrap_or(l.len());
                    let _ = e.write_all(&l[..n]);
                }
                let _ = e.write_all(b"\n");
            }
            return false;
        }
        PEAK.fetch_max(now, Ordering::Relaxed);
        true
    }
}

// SAFETY: forwards to the system allocator; only counts bytes (and refuses
// beyond the cap, returning null as an allocator may).
unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if !self.grow(l.size()) {
            return std::ptr::null_mut();
        }
        let p = unsafe { System.alloc(l) };
        if p.is_null() {
            LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        if !self.grow(l.size()) {
            return std::ptr::null_mut();
        }
        let p = unsafe { System.alloc_zeroed(l) };
        if p.is_null() {
            LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if n > l.size() && !self.grow(n - l.size()) {
            return std::ptr::null_mut();
        }
        let q = unsafe { System.realloc(p, l, n) };
        if q.is_null() {
            if n > l.size() {
                LIVE.fetch_sub(n - l.size(), Ordering::Relaxed);
            }
        } else if n < l.size() {
            LIVE.fetch_sub(l.size() - n, Ordering::Relaxed);
        }
        q
    }
}

#[global_allocator]
static GLOBAL: Peak = Peak;

/// One measurement at a time.
static SERIAL: Mutex<()> = Mutex::new(());

/// Peak live bytes of `f` above those live when it started.
fn peak_of<T>(label: &str, f: impl FnOnce() -> T) -> (usize, T) {
    {
        let mut l = LABEL.lock().unwrap_or_else(|e| e.into_inner());
        *l = [0; 200];
        let b = label.as_bytes();
        let n = b.len().min(199);
        l[..n].copy_from_slice(&b[..n]);
    }
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let r = f();
    (PEAK.load(Ordering::Relaxed).saturating_sub(base), r)
}

/// Every `*.toml` under `dir`, sorted.
fn tomls(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    v.sort();
    for p in v {
        if p.is_dir() {
            tomls(&p, out);
        } else if p.extension().is_some_and(|e| e == "toml") {
            out.push(p);
        }
    }
}

/// The shipped examples that are complete models (the include fragments
/// of examples/rub_forms/ are not).
fn examples() -> Vec<(PathBuf, whirl::model::Model)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut files = Vec::new();
    tomls(&root, &mut files);
    let models: Vec<_> = files
        .into_iter()
        .filter_map(|f| whirl::model::Model::from_file(&f).ok().map(|m| (f, m)))
        .collect();
    assert!(models.len() >= 40, "only {} examples parse", models.len());
    models
}

fn budget(cmd: &str) -> usize {
    BUDGETS.iter().find(|(c, _)| *c == cmd).expect("budget").1
}

/// Measure `run` on every example, print the table and assert the budget.
fn measure(cmd: &str, run: impl Fn(&Path) -> Option<String>) {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let limit = budget(cmd);
    let mut rows = Vec::new();
    for (path, _) in examples() {
        let name = path
            .strip_prefix(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples"))
            .unwrap_or(&path)
            .display()
            .to_string();
        let (peak, note) = peak_of(&format!("whirl {cmd} examples/{name}"), || run(&path));
        rows.push((peak, name, note));
    }
    rows.sort_by_key(|r| std::cmp::Reverse(r.0));
    eprintln!(
        "{cmd}: peak live heap per example (budget {} MiB), largest first:",
        limit / MIB
    );
    for (peak, name, note) in &rows {
        eprintln!(
            "  {:>9.2} MiB  {name}{}",
            *peak as f64 / MIB as f64,
            note.as_deref()
                .map(|n| format!("  ({n})"))
                .unwrap_or_default()
        );
    }
    let over: Vec<String> = rows
        .iter()
        .filter(|r| r.0 > limit)
        .map(|r| format!("{} ({:.1} MiB)", r.1, r.0 as f64 / MIB as f64))
        .collect();
    assert!(
        over.is_empty(),
        "`whirl {cmd}` is over its budget of {} MiB on: {}",
        limit / MIB,
        over.join(", ")
    );
}

/// `whirl check`: parse, build (incl. modal damping), ball-bearing statics
/// or the static deflection under gravity.
#[test]
fn check_stays_within_its_memory_budget() {
    measure("check", |path| {
        let m = whirl::model::Model::from_file(path).expect("parses");
        let sys = match whirl::build_system(&m) {
            Ok(s) => s,
            Err(e) => return Some(format!("build: {e}")),
        };
        if !m.ball_bearings.is_empty() {
            let el = whirl::solve::problem::ball_bearing_elements(&m, &sys).ok()?;
            let _ = whirl::solve::statics::static_equilibrium(&sys, &el);
        } else if m.gravity.is_some() {
            let _ = whirl::solve::statics::static_deflection(&sys);
        }
        None
    });
}

/// `whirl modal` (default: 8 modes at 0 rpm).
#[test]
fn modal_stays_within_its_memory_budget() {
    measure("modal", |path| {
        let m = whirl::model::Model::from_file(path).expect("parses");
        let (sys, _) = match whirl::build_linear_system(&m) {
            Ok(s) => s,
            Err(e) => return Some(format!("build: {e}")),
        };
        let n = 8.min(sys.n());
        whirl::solve::modal::modes(&sys, 0.0, n)
            .err()
            .map(|e| format!("modes: {e}"))
    });
}

/// `whirl campbell` with its default grid (0:10000:101 rpm, 8 modes).
#[test]
fn campbell_stays_within_its_memory_budget() {
    let grid: Vec<f64> = (0..101).map(|k| 100.0 * k as f64).collect();
    measure("campbell", |path| {
        let m = whirl::model::Model::from_file(path).expect("parses");
        let (sys, _) = match whirl::build_linear_system(&m) {
            Ok(s) => s,
            Err(e) => return Some(format!("build: {e}")),
        };
        let n = 8.min(sys.n());
        whirl::solve::campbell::campbell(&sys, &grid, n, 1.0)
            .err()
            .map(|e| format!("campbell: {e}"))
    });
}

/// `whirl simulate` up to and including its first step: the run set-up,
/// the integrator's state and the recorder (the run is cancelled before it
/// starts, so it stops after one step).
#[test]
fn simulate_set_up_stays_within_its_memory_budget() {
    measure("simulate", |path| {
        let m = whirl::model::Model::from_file(path).expect("parses");
        m.solver.as_ref()?;
        let sys = match whirl::build_system(&m) {
            Ok(s) => s,
            Err(e) => return Some(format!("build: {e}")),
        };
        let mut run = match whirl::solve::problem::TransientProblem::from_model(&m, &sys) {
            Ok(r) => r,
            Err(e) => return Some(format!("set-up: {e}")),
        };
        run.set_control(whirl::solve::transient::Control {
            cancel: Some(Arc::new(AtomicBool::new(true))),
            progress: None,
        });
        match run.run(&sys) {
            Ok(r) => Some(format!("{} after {} steps", r.status.as_str(), r.steps)),
            Err(e) => Some(format!("run: {e}")),
        }
    });
}

/// The old defect itself: runs of 1e16 steps (each method) whose recorder
/// would reserve t_end/dt rows up front, and of 1e305 steps (t_end/dt
/// beyond usize), whose reservation `steps + 2` overflowed. Set up and cancelled, they stay
/// within the `simulate` budget (or are refused before anything is
/// allocated, which is as good).
#[test]
fn huge_step_counts_do_not_reserve_memory_up_front() {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/good_input/small_rotor.toml"),
    )
    .expect("small_rotor.toml");
    let runs = [
        "[solver]\ndt = 1e-4\nt_end = 1e12\n",
        "[solver]\ndt = 1e-15\nt_end = 0.1\n",
        "[solver]\nmethod = \"hht\"\ndt = 1e-15\nt_end = 0.1\n",
        "[solver]\nmethod = \"rk4\"\ndt = 1e-15\nt_end = 0.1\n",
        "[solver]\nmethod = \"dopri5\"\nt_end = 1e12\noutput_dt = 1e-4\n",
        // t_end/dt saturates usize: the capacity `steps + 2` overflowed
        // (a panic in builds with overflow checks, found by the fuzzer)
        "[solver]\ndt = 1e-5\nt_end = 1e300\n",
        "[solver]\nmethod = \"rk4\"\ndt = 1e-5\nt_end = 1e300\n",
        "[solver]\nmethod = \"dopri5\"\nt_end = 1e300\noutput_dt = 1e-5\n",
    ];
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let limit = budget("simulate");
    for solver in runs {
        let src = format!("{base}\n[[unbalance]]\nnode = 5\nmagnitude = 1e-5\n\n[speed]\nrpm = 3000.0\n\n{solver}");
        let label = format!("simulate set-up of {}", solver.replace('\n', " "));
        let (peak, note) = peak_of(&label, || {
            let m = whirl::model::Model::from_toml_str(&src, "huge.toml").ok()?;
            let sys = whirl::build_system(&m).ok()?;
            let mut run = whirl::solve::problem::TransientProblem::from_model(&m, &sys).ok()?;
            run.set_control(whirl::solve::transient::Control {
                cancel: Some(Arc::new(AtomicBool::new(true))),
                progress: None,
            });
            Some(run.run(&sys).map(|r| r.steps))
        });
        eprintln!(
            "  {:>9.2} MiB  {label}  ({note:?})",
            peak as f64 / MIB as f64
        );
        assert!(
            peak <= limit,
            "{label}: {:.1} MiB up front, budget {} MiB",
            peak as f64 / MIB as f64,
            limit / MIB
        );
    }
}

/// The meter itself: a 64 MiB vector shows as ≥ 64 MiB, and freed memory
/// does not count against the next measurement.
#[test]
fn the_meter_sees_a_large_allocation() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (p, v) = peak_of("meter", || vec![1u8; 64 * MIB]);
    // the meter counts every thread: the test harness may free another
    // test's captured output (kilobytes) while this one measures, which
    // lowers the live count under the vector; 1 MiB covers that and is far
    // below the 64 MiB the meter must see
    assert!(p + MIB >= 64 * MIB, "{p}");
    drop(v);
    let (q, _) = peak_of("meter", || vec![0u8; 1024]);
    assert!(q < MIB, "{q}");
}
