//! `--report`: the HTML run report.
//!
//! - its numbers are the ones in `summary.json` and it holds every figure
//!   the run wrote, inline as SVG, with nothing external;
//! - a report that cannot be written is one error line naming the file;
//! - `unbalance` and `campbell` write one too;
//! - in headless Chromium (issue 5) the page loads without console messages
//!   and without loading any resource, every figure has a non-empty box
//!   inside the page, and the screenshot shows each figure (coloured data
//!   pixels inside every figure's box). Skipped, loudly, only when no
//!   Chromium binary is installed; CI (`.ci/run`) installs Debian's
//!   `chromium` first.

use crate::common::{example, read_json, two_disk, whirl, TempDir};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Names of the `*.svg` figures in `dir`, sorted.
fn svg_figures(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.strip_suffix(".svg").map(str::to_string)
        })
        .collect();
    v.sort();
    v
}

/// The `data-figure` names of the report's figures, in page order.
fn report_figures(html: &str) -> Vec<String> {
    html.split("data-figure=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].to_string())
        .collect()
}

/// Runs case 3 (paper 001, full annular rub) with `--report` into `dir`.
fn case3_report(dir: &TempDir) -> (Value, String) {
    let out = dir.path().display().to_string();
    let model = example("rub_forms/case3.toml").display().to_string();
    let run = whirl(["simulate", &model, "--out", &out, "--quiet", "--report"]);
    let stdout = run.expect_ok();
    assert!(stdout.contains("report.html"), "{stdout}");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    (read_json(&dir.join("summary.json")), html)
}

#[test]
fn report_shows_the_summary_values_and_every_figure_written() {
    let dir = TempDir::new("report");
    let (s, html) = case3_report(&dir);
    // --report implies --plots: every SVG written is in the page, once
    let written = svg_figures(dir.path());
    assert!(written.len() >= 5, "{written:?}");
    let mut shown = report_figures(&html);
    assert_eq!(shown.len(), written.len(), "{shown:?} vs {written:?}");
    shown.sort();
    assert_eq!(shown, written);
    assert_eq!(html.matches("<svg").count(), written.len());
    // self-contained: no script, no stylesheet link, no fetched URL
    let rest = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    for bad in [
        "<script", "<link", "<img", "src=", "url(", "http:", "https:",
    ] {
        assert!(!rest.contains(bad), "report contains {bad}");
    }
    // the header and the run table carry the summary's values
    assert!(html.contains("<title>Run report: paper001_case3</title>"));
    for key in ["model_sha256", "whirl_version", "model"] {
        let v = s[key].as_str().unwrap();
        assert!(html.contains(&format!("<dd>{v}</dd>")), "{key} {v}");
    }
    let row = |k: &str, v: String| format!("<th scope=\"row\">{k}</th><td class=\"num\">{v}</td>");
    assert!(html.contains(&row("steps", s["steps"].to_string())));
    assert!(html.contains(&row("rejected steps", s["rejected_steps"].to_string())));
    // the contact row: the summary's numbers, formatted by the report's rule
    let c = &s["contacts"]["rub"];
    let fmt = |v: &Value, unit: &str| {
        let x = v.as_f64().unwrap();
        let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.d$}{unit}")
    };
    let contact_row = format!(
        "<td>rub</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>",
        fmt(&c["contact_fraction"], ""),
        c["impacts"],
        fmt(&c["longest_contact_s"], " s"),
        fmt(&c["max_normal_force_n"], " N"),
        fmt(&c["mean_normal_force_in_contact_n"], " N"),
    );
    assert!(html.contains(&contact_row), "{contact_row}");
    // classification (issue 5: case 3 is full annular rub) as in the summary
    let k = &s["classification"];
    assert_eq!(k["rub"], "full_annular");
    assert_eq!(k["contacts"]["rub"]["rub"], "full_annular");
    assert!(html.contains("<th scope=\"row\">rub</th><td>full annular</td>"));
    let whirl_dir = k["whirl"].as_str().unwrap();
    assert!(html.contains(&format!(
        "<th scope=\"row\">whirl direction</th><td>{whirl_dir}</td>"
    )));
    // the spectral lines: each peak's order label in the page; the strongest
    // line of the steady full annular rub is the synchronous 1×
    let peaks = s["spectrum_peaks"].as_array().unwrap();
    assert!(!peaks.is_empty());
    assert_eq!(peaks[0]["order"], "1×");
    for p in peaks.iter().filter(|p| p["order"].is_string()) {
        let o = p["order"].as_str().unwrap();
        assert!(html.contains(&format!("<td>{o}</td>")), "{o}");
    }
    // the report step is timed, and fast (issue 5: < 0.3 s)
    let secs = s["report_seconds"].as_f64().unwrap();
    assert!(secs > 0.0 && secs < 0.3, "report_seconds {secs}");
}

#[test]
fn a_report_that_cannot_be_written_is_one_error_line_naming_the_file() {
    let dir = TempDir::new("report-unwritable");
    std::fs::create_dir_all(dir.join("report.html")).unwrap();
    let out = dir.path().display().to_string();
    let model = two_disk().display().to_string();
    let run = whirl(["simulate", &model, "--out", &out, "--quiet", "--report"]);
    run.expect_code(1);
    let line = run.error_line();
    assert!(
        line.contains("cannot write the report")
            && line.contains(&dir.join("report.html").display().to_string()),
        "{line}"
    );
    // the run's other outputs are there, and no temporary file is left
    assert!(dir.join("summary.json").is_file());
    for e in std::fs::read_dir(dir.path()).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "{name}");
    }
}

#[test]
fn a_diverged_run_reports_its_diagnosis() {
    let dir = TempDir::new("report-diverged");
    let out = dir.path().display().to_string();
    let model = crate::common::fixture("simulate_input/rk4_too_large_step.toml")
        .display()
        .to_string();
    whirl(["simulate", &model, "--out", &out, "--quiet", "--report"]).expect_code(1);
    let s = read_json(&dir.join("summary.json"));
    assert_eq!(s["status"], "diverged");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let notice = &html[html
        .find("<p class=\"notice error\">Diverged")
        .expect("error notice")..];
    let notice = &notice[..notice.find("</p>").unwrap()];
    // the summary's diagnosis, HTML-escaped (it contains `<`)
    let diagnosis = s["diagnosis"].as_str().unwrap();
    assert!(diagnosis.contains('<'));
    assert!(notice.contains(&diagnosis.replace('<', "&lt;")), "{notice}");
    // the figures drawn before the divergence are all in the page
    let mut shown = report_figures(&html);
    shown.sort();
    assert!(!shown.is_empty());
    assert_eq!(shown, svg_figures(dir.path()));
}

#[test]
fn simulate_help_documents_the_report() {
    let out = whirl(["simulate", "--help"]).expect_ok().to_string();
    assert!(
        out.contains("--report") && out.contains("report.html"),
        "{out}"
    );
    for cmd in ["unbalance", "campbell"] {
        let out = whirl([cmd, "--help"]).expect_ok().to_string();
        assert!(out.contains("--report"), "{cmd}: {out}");
    }
}

#[test]
fn unbalance_and_campbell_write_reports() {
    let model = two_disk().display().to_string();
    for (cmd, extra, table) in [
        ("unbalance", "300:9000:200", "Response peaks"),
        ("campbell", "0:8000:21", "Critical speeds"),
    ] {
        let dir = TempDir::new(cmd);
        let out = dir.path().display().to_string();
        whirl([
            cmd,
            &model,
            "--speeds-rpm",
            extra,
            "--out",
            &out,
            "--report",
        ])
        .expect_ok();
        let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
        assert_eq!(report_figures(&html), [cmd], "{cmd}");
        assert!(html.contains(table), "{cmd}");
        let s = read_json(&dir.join("summary.json"));
        let rows = if cmd == "unbalance" {
            &s["peaks"]
        } else {
            &s["critical_speeds"]
        };
        let n = rows.as_array().unwrap().len();
        assert!(n > 0, "{cmd}: {s}");
        // one table row per peak / critical speed (+ the header row)
        let table_html = &html[html.find(table).unwrap()..];
        let table_html = &table_html[..table_html.find("</table>").unwrap()];
        assert_eq!(table_html.matches("<tr>").count(), n + 1, "{cmd}");
    }
}

/// A Chromium binary on PATH (`chromium`, Debian's name, first).
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Output of one headless Chromium run.
struct Browser {
    stdout: String,
    stderr: String,
}

/// Runs headless Chromium on `page` with `args`, a fresh profile in `work`,
/// output to files (no pipe to fill); killed after 60 s.
fn run_chromium(bin: &Path, work: &Path, tag: &str, page: &Path, args: &[String]) -> Browser {
    let profile = work.join(format!("profile-{tag}"));
    let (out_path, err_path) = (
        work.join(format!("{tag}.stdout")),
        work.join(format!("{tag}.stderr")),
    );
    let mut child = Command::new(bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", bin.display()));
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let b = Browser {
                stdout: std::fs::read_to_string(&out_path).unwrap_or_default(),
                stderr: std::fs::read_to_string(&err_path).unwrap_or_default(),
            };
            assert!(
                status.success(),
                "chromium ({tag}) failed: {status}\n{}",
                b.stderr
            );
            return b;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium ({tag}) did not finish within 60 s; killed\n{}",
                std::fs::read_to_string(&err_path).unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Console lines of a Chromium log. This Chromium logs every console
/// message as `INFO:CONSOLE` whatever its level (an uncaught exception as
/// `"Uncaught …"`); the report has no script, so any console line is the
/// browser reporting a problem with the page.
fn console_lines(log: &str) -> Vec<&str> {
    log.lines()
        .filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught"))
        .collect()
}

/// Measures the page after layout: figures, those with an SVG box of at
/// least 100×100 px inside the page, their boxes, the page height, the
/// resources the page loaded (Resource Timing: network fetches) and the
/// elements referring to any other file (local files are not in Resource
/// Timing) — none of either expected. Appended to a copy of the
/// report for the test only; runs synchronously at the end of the body.
const PROBE: &str = r#"<script>
(function () {
  var doc = document.documentElement;
  var W = doc.scrollWidth, H = doc.scrollHeight;
  var figs = Array.prototype.slice.call(document.querySelectorAll("figure"));
  var boxes = [];
  figs.forEach(function (f) {
    var s = f.querySelector("svg");
    if (!s) return;
    var r = s.getBoundingClientRect();
    var x = r.left + window.scrollX, y = r.top + window.scrollY;
    if (r.width >= 100 && r.height >= 100 && x >= 0 && y >= 0 && x + r.width <= W + 1 && y + r.height <= H + 1) {
      boxes.push([Math.round(x), Math.round(y), Math.floor(r.width), Math.floor(r.height)].join(","));
    }
  });
  var b = document.body;
  b.setAttribute("data-probe-figures", String(figs.length));
  b.setAttribute("data-probe-visible", String(boxes.length));
  b.setAttribute("data-probe-boxes", boxes.join(";"));
  b.setAttribute("data-probe-height", String(Math.ceil(H)));
  b.setAttribute("data-probe-resources", String(performance.getEntriesByType("resource").length));
  b.setAttribute("data-probe-references", String(document.querySelectorAll("[src],[href],[srcset],[data],link,iframe,object,embed").length));
})();
</script>"#;

/// Attribute `name` of the dumped `<body>`.
fn body_attr<'a>(dom: &'a str, name: &str) -> &'a str {
    let key = format!("{name}=\"");
    let a = dom
        .find(&key)
        .unwrap_or_else(|| panic!("{name} not in the dumped DOM (probe did not run?)"))
        + key.len();
    &dom[a..a + dom[a..].find('"').unwrap()]
}

#[test]
fn report_in_headless_chromium_has_no_console_errors_and_shows_every_figure() {
    let Some(bin) = chromium() else {
        assert!(
            std::env::var_os("WHIRL_REQUIRE_CHROMIUM").is_none(),
            "WHIRL_REQUIRE_CHROMIUM is set but no chromium binary is on PATH"
        );
        eprintln!(
            "\n{bar}\nSKIPPED: report_in_headless_chromium…: no chromium binary on PATH \
             (tried chromium, chromium-browser, google-chrome).\nInstall it \
             (Debian: apt-get install chromium); CI's .ci/run does.\n{bar}\n",
            bar = "!".repeat(78)
        );
        return;
    };
    let dir = TempDir::new("chromium");
    let (_, html) = case3_report(&dir);
    let written = svg_figures(dir.path());
    let names = report_figures(&html);
    let work = TempDir::new("chromium-work");
    std::fs::create_dir_all(work.path()).unwrap();
    let report = std::fs::canonicalize(dir.join("report.html")).unwrap();

    // (1) layout: a copy with the probe, read back with --dump-dom
    let probe_page = dir.path().join("probe.html");
    let at = html.rfind("</body>").expect("report has a </body>");
    std::fs::write(
        &probe_page,
        format!("{}{PROBE}\n{}", &html[..at], &html[at..]),
    )
    .unwrap();
    let probe_page = std::fs::canonicalize(probe_page).unwrap();
    let b = run_chromium(
        &bin,
        work.path(),
        "dom",
        &probe_page,
        &["--window-size=1400,1000".into(), "--dump-dom".into()],
    );
    let console = console_lines(&b.stderr);
    assert!(
        console.is_empty(),
        "console messages (probe page):\n{}",
        console.join("\n")
    );
    let figures: usize = body_attr(&b.stdout, "data-probe-figures").parse().unwrap();
    let visible: usize = body_attr(&b.stdout, "data-probe-visible").parse().unwrap();
    assert_eq!(
        figures,
        written.len(),
        "figures in the page vs SVGs written {written:?}"
    );
    assert_eq!(
        visible, figures,
        "figures with a non-empty box inside the page"
    );
    assert_eq!(
        body_attr(&b.stdout, "data-probe-resources"),
        "0",
        "resources loaded"
    );
    assert_eq!(
        body_attr(&b.stdout, "data-probe-references"),
        "0",
        "references to other files"
    );
    let height: u32 = body_attr(&b.stdout, "data-probe-height").parse().unwrap();
    let boxes: Vec<[u32; 4]> = body_attr(&b.stdout, "data-probe-boxes")
        .split(';')
        .map(|s| {
            let v: Vec<u32> = s.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    assert!((1000..16_000).contains(&height), "page height {height}");

    // (2) the report itself: no console message, and a full-page screenshot
    let shot = work.join("report.png");
    let b = run_chromium(
        &bin,
        work.path(),
        "shot",
        &report,
        &[
            format!("--window-size=1400,{height}"),
            format!("--screenshot={}", shot.display()),
        ],
    );
    let console = console_lines(&b.stderr);
    assert!(
        console.is_empty(),
        "console messages (report):\n{}",
        console.join("\n")
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&shot).expect("chromium wrote no screenshot"),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1400, height));
    let channels = info.color_type.samples();
    let px = |x: u32, y: u32| {
        let i = (y as usize * info.width as usize + x as usize) * channels;
        (buf[i], buf[i + 1], buf[i + 2])
    };
    // every figure's box shows drawn data: coloured (palette) pixels, not
    // only white background and grey axes
    for (k, [x, y, w, h]) in boxes.iter().copied().enumerate() {
        let (mut inked, mut coloured, mut total) = (0usize, 0usize, 0usize);
        for yy in (y..(y + h).min(info.height)).step_by(2) {
            for xx in (x..(x + w).min(info.width)).step_by(2) {
                let (r, g, b) = px(xx, yy);
                total += 1;
                if r.min(g).min(b) < 200 {
                    inked += 1;
                }
                if r.max(g).max(b) - r.min(g).min(b) > 60 {
                    coloured += 1;
                }
            }
        }
        assert!(
            // (a settled period-1 Poincaré map is a single cluster of dots:
            // a few dozen coloured pixels at this sampling)
            inked * 200 > total && coloured >= 16,
            "figure {} ({}) at {x},{y} {w}x{h}: {inked} inked, {coloured} coloured of {total} pixels",
            k + 1,
            names.get(k).map(String::as_str).unwrap_or("?")
        );
    }
    // and the page outside the figures is not blank either (tables, text)
    let top: usize = (0..height.min(800))
        .step_by(2)
        .flat_map(|y| (0..1400).step_by(4).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let (r, g, b) = px(x, y);
            r.min(g).min(b) < 128
        })
        .count();
    assert!(
        top > 500,
        "the top of the page looks blank ({top} dark pixels)"
    );
    // keep a small copy for a human when asked (never in the repository)
    if let Some(keep) = std::env::var_os("WHIRL_REPORT_SCREENSHOT") {
        std::fs::copy(&shot, keep).unwrap();
    }
}
