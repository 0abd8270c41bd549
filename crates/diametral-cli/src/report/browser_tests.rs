//! Browser tests: headless Chromium (Debian's `chromium` package) opens the report, finds no
//! script or console errors, sees every plot rendered, sees the animation move (screenshots
//! at two times differ in the robot's region) and sees a stall as it happens.
//!
//! Without Chromium the tests skip with a message, unless `DIAMETRAL_REQUIRE_BROWSER=1` (set
//! by `.ci/run`, which installs Chromium), in which case they fail. `DIAMETRAL_CHROMIUM` may
//! name the browser binary.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::render_html;
use super::tests::fixture;

const SKIP: &str = "skipping browser test: install Debian's chromium (apt-get install chromium) \
                    or set DIAMETRAL_REQUIRE_BROWSER=1 to require it";

/// Longest one browser run may take.
const TIMEOUT: Duration = Duration::from_secs(120);

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("DIAMETRAL_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|n| dir.join(n)))
        .find(|p| p.is_file())
}

/// The browser, or `None` (after printing why) when the test should skip.
fn browser() -> Option<Browser> {
    match find_chromium() {
        Some(exe) => Some(Browser { exe }),
        None if std::env::var("DIAMETRAL_REQUIRE_BROWSER").as_deref() == Ok("1") => {
            panic!(
                "DIAMETRAL_REQUIRE_BROWSER=1 but no `chromium` on PATH: install Debian's chromium \
                 (apt-get install chromium)"
            )
        }
        None => {
            eprintln!("{SKIP}");
            None
        }
    }
}

struct Browser {
    exe: PathBuf,
}

/// What one browser run printed.
struct Run {
    stdout: String,
    stderr: String,
}

impl Run {
    /// Console messages the page produced (Chromium logs every one with `CONSOLE`).
    fn console_lines(&self) -> Vec<&str> {
        self.stderr
            .lines()
            .filter(|l| l.contains(":CONSOLE"))
            .collect()
    }
}

impl Browser {
    fn run(&self, url: &str, extra: &[String]) -> Run {
        let profile = tempfile::tempdir().unwrap();
        let mut cmd = Command::new(&self.exe);
        cmd.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
        let mut child = cmd.spawn().expect("cannot start chromium");
        let mut out = child.stdout.take().unwrap();
        let mut err = child.stderr.take().unwrap();
        let out_thread = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = out.read_to_string(&mut s);
            s
        });
        let err_thread = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = err.read_to_string(&mut s);
            s
        });
        let start = Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if start.elapsed() > TIMEOUT {
                let _ = child.kill();
                let _ = child.wait();
                panic!("chromium did not finish within {TIMEOUT:?} for {url}");
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        let run = Run {
            stdout: out_thread.join().unwrap(),
            stderr: err_thread.join().unwrap(),
        };
        assert!(
            status.success(),
            "chromium failed ({status}) on {url}:\n{}",
            run.stderr
        );
        run
    }

    /// The DOM after the page's scripts ran.
    fn dump_dom(&self, url: &str) -> Run {
        self.run(
            url,
            &[
                "--window-size=1000,900".to_string(),
                "--virtual-time-budget=3000".to_string(),
                "--dump-dom".to_string(),
            ],
        )
    }

    /// A screenshot of the top `height` pixels of the page, 1000 px wide.
    fn screenshot(&self, url: &str, height: u32, file: &Path) -> Image {
        self.run(
            url,
            &[
                format!("--window-size=1000,{height}"),
                "--virtual-time-budget=3000".to_string(),
                format!("--screenshot={}", file.display()),
            ],
        );
        Image::read(file)
    }
}

/// A decoded screenshot.
struct Image {
    width: usize,
    height: usize,
    channels: usize,
    data: Vec<u8>,
}

impl Image {
    fn read(path: &Path) -> Self {
        let file = std::fs::File::open(path)
            .unwrap_or_else(|e| panic!("no screenshot at {}: {e}", path.display()));
        let decoder = png::Decoder::new(std::io::BufReader::new(file));
        let mut reader = decoder.read_info().unwrap();
        let mut data = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut data).unwrap();
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        data.truncate(info.buffer_size());
        Self {
            width: info.width as usize,
            height: info.height as usize,
            channels: info.color_type.samples(),
            data,
        }
    }

    fn pixel(&self, x: usize, y: usize) -> &[u8] {
        let i = (y * self.width + x) * self.channels;
        &self.data[i..i + self.channels.min(3)]
    }
}

/// Writes the report of `fixture_name` into a temporary directory; returns it and its URL.
fn write_report(
    fixture_name: &str,
    edit: impl Fn(String) -> String,
) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let html = edit(render_html(&fixture(fixture_name)).unwrap());
    let path = dir.path().join("report.html");
    std::fs::write(&path, html).unwrap();
    let url = format!("file://{}", path.display());
    (dir, url)
}

/// The value of attribute `name` on the first element whose start tag contains `marker`.
fn attr(dom: &str, marker: &str, name: &str) -> Option<String> {
    let i = dom.find(marker)?;
    let start = dom[..i].rfind('<')?;
    let end = i + dom[i..].find('>')?;
    let tag = &dom[start..end];
    let key = format!(" {name}=\"");
    let j = tag.find(&key)? + key.len();
    Some(tag[j..j + tag[j..].find('"')?].to_string())
}

fn text_of(dom: &str, marker: &str) -> String {
    let i = dom.find(marker).unwrap_or_else(|| panic!("no {marker}"));
    let start = i + dom[i..].find('>').unwrap() + 1;
    let end = start + dom[start..].find('<').unwrap();
    dom[start..end].to_string()
}

/// The page loaded, its scripts ran and nothing reported an error.
fn assert_clean(run: &Run) {
    let dom = &run.stdout;
    assert_eq!(
        attr(dom, "<body", "data-ok").as_deref(),
        Some("1"),
        "the page's scripts did not finish"
    );
    assert_eq!(
        attr(dom, "<html", "data-errors"),
        None,
        "script errors: {}",
        text_of(dom, "id=\"js-errors\"")
    );
    assert_eq!(text_of(dom, "id=\"js-errors\""), "");
    assert!(
        run.console_lines().is_empty(),
        "console messages: {:#?}",
        run.console_lines()
    );
}

#[test]
fn report_opens_without_errors_and_shows_every_plot() {
    let Some(b) = browser() else { return };
    let (_dir, url) = write_report("completed", |h| h);
    let run = b.dump_dom(&format!("{url}#t=0.3"));
    assert_clean(&run);
    let dom = &run.stdout;
    assert_eq!(attr(dom, "<body", "data-plots").as_deref(), Some("4"));
    assert_eq!(attr(dom, "<body", "data-plots-ok").as_deref(), Some("4"));
    for id in ["plot-gait", "plot-motion", "plot-forces", "plot-energy"] {
        assert_eq!(
            attr(dom, &format!("id=\"{id}\""), "data-plot-ok").as_deref(),
            Some("1"),
            "{id} did not render"
        );
    }
    // The hash set the animation time; the controls are there.
    assert_eq!(
        attr(dom, "id=\"anim-svg\"", "data-t").as_deref(),
        Some("0.3000")
    );
    assert!(text_of(dom, "id=\"status\"").contains("t = 0.300 s"));
    assert!(
        dom.contains("id=\"play\"") && dom.contains("id=\"scrub\"") && dom.contains("id=\"speed\"")
    );
    assert_eq!(
        attr(dom, "id=\"contact-0\"", "visibility").as_deref(),
        Some("visible")
    );
}

#[test]
fn animation_moves() {
    let Some(b) = browser() else { return };
    let (dir, url) = write_report("completed", |h| h);
    let layout = b.dump_dom(&format!("{url}#t=0.25"));
    assert_clean(&layout);
    let height: u32 = attr(&layout.stdout, "<body", "data-page-height")
        .unwrap()
        .parse()
        .unwrap();
    let rect: Vec<usize> = attr(&layout.stdout, "id=\"anim-svg\"", "data-rect")
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let (x0, y0, w, h) = (rect[0], rect[1], rect[2], rect[3]);
    assert!(w > 100 && h > 100, "stage {rect:?}");
    let a = b.screenshot(&format!("{url}#t=0.25"), height, &dir.path().join("a.png"));
    let c = b.screenshot(&format!("{url}#t=1.0"), height, &dir.path().join("b.png"));
    assert!(
        a.width >= x0 + w && a.height >= y0 + h,
        "screenshot too small"
    );
    assert_eq!((a.width, a.height), (c.width, c.height));
    let (mut differ, mut inked) = (0usize, 0usize);
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let (p, q) = (a.pixel(x, y), c.pixel(x, y));
            if p != q {
                differ += 1;
            }
            if p.iter().any(|&v| v < 200) {
                inked += 1;
            }
        }
    }
    assert!(inked > 2000, "the stage looks empty ({inked} dark pixels)");
    assert!(
        differ > 2000,
        "the robot did not move between t = 0.25 s and t = 1 s ({differ} pixels differ)"
    );
    // Outside the stage (the plots above it) the two screenshots are the same.
    let above = (0..y0.saturating_sub(200).min(2000))
        .flat_map(|y| (0..a.width).map(move |x| (x, y)))
        .filter(|&(x, y)| a.pixel(x, y) != c.pixel(x, y))
        .count();
    assert_eq!(above, 0, "pixels above the stage changed");
}

#[test]
fn stall_is_shown_as_it_happens() {
    let Some(b) = browser() else { return };
    let (_dir, url) = write_report("stalled", |h| h);
    let before = b.dump_dom(&format!("{url}#t=0.5"));
    assert_clean(&before);
    let status = text_of(&before.stdout, "id=\"status\"");
    assert!(
        status.contains("Phase II") && !status.contains("stall"),
        "{status}"
    );
    let after = b.dump_dom(&format!("{url}#t=1.0"));
    assert_clean(&after);
    let status = text_of(&after.stdout, "id=\"status\"");
    assert!(
        status.contains("Phase II stall at \u{3b2} = 88.41\u{b0}"),
        "{status}"
    );
    assert_eq!(
        attr(&after.stdout, "id=\"status\"", "class").as_deref(),
        Some("status alert")
    );
    let end = b.dump_dom(&format!("{url}#t=2"));
    assert_clean(&end);
    let status = text_of(&end.stdout, "id=\"status\"");
    assert!(
        status.contains("fell back") && status.contains("stalled"),
        "{status}"
    );
}

#[test]
fn not_started_report_opens_without_errors() {
    let Some(b) = browser() else { return };
    let (_dir, url) = write_report("not_started", |h| h);
    let run = b.dump_dom(&url);
    assert_clean(&run);
    // The closed-form Phase I: the gait diagram and the profiles.
    assert_eq!(
        attr(&run.stdout, "<body", "data-plots").as_deref(),
        Some("2")
    );
    assert!(run.stdout.contains("id=\"anim-none\""));
    assert!(run.stdout.contains("id=\"checks-table\""));
}

#[test]
fn the_harness_detects_script_errors() {
    // A broken page must fail `assert_clean`, or the tests above prove nothing.
    let Some(b) = browser() else { return };
    let (_dir, url) = write_report("completed", |h| {
        h.replace("</body>", "<script>notDefinedAnywhere();</script></body>")
    });
    let run = b.dump_dom(&url);
    assert_eq!(
        attr(&run.stdout, "<html", "data-errors").as_deref(),
        Some("1")
    );
    assert!(text_of(&run.stdout, "id=\"js-errors\"").contains("notDefinedAnywhere"));
    assert!(!run.console_lines().is_empty());
    assert!(std::panic::catch_unwind(|| assert_clean(&run)).is_err());
}

/// The DOM of the page at `url` laid out `width` px wide and 900 px high. Headless
/// Chromium's window is at least 500 px wide, so a narrower layout is made in an iframe of
/// that width inside a wrapper page (in `dir`), which copies what the tests read: the body's
/// and the root's attributes, `#js-errors` and the first failed check.
fn dump_dom_at(b: &Browser, dir: &Path, url: &str, width: u32) -> Run {
    if width >= 500 {
        return b.run(
            url,
            &[
                format!("--window-size={width},900"),
                "--virtual-time-budget=3000".to_string(),
                "--dump-dom".to_string(),
            ],
        );
    }
    let wrapper = dir.join(format!("phone-{width}.html"));
    std::fs::write(
        &wrapper,
        format!(
            "<!DOCTYPE html><html><body><iframe id=\"frame\" src=\"{url}\" \
             style=\"width:{width}px;height:900px;border:0\"></iframe><script>\n\
             document.getElementById('frame').addEventListener('load', function () {{\n\
               var d = this.contentDocument;\n\
               var copy = function (from, to) {{ for (var i = 0; i < from.attributes.length; i++) {{\n\
                 to.setAttribute(from.attributes[i].name, from.attributes[i].value); }} }};\n\
               copy(d.body, document.body);\n\
               copy(d.documentElement, document.documentElement);\n\
               ['#js-errors', '.failed-check'].forEach(function (q) {{\n\
                 var el = d.querySelector(q);\n\
                 if (el) {{ document.body.appendChild(document.importNode(el, true)); }} }});\n\
             }});\n</script></body></html>"
        ),
    )
    .unwrap();
    b.run(
        &format!("file://{}", wrapper.display()),
        &[
            "--window-size=1000,900".to_string(),
            "--allow-file-access-from-files".to_string(),
            "--virtual-time-budget=3000".to_string(),
            "--dump-dom".to_string(),
        ],
    )
}

#[test]
fn the_first_failed_check_is_on_the_first_screen() {
    let Some(b) = browser() else { return };
    for (name, first) in [
        ("stalled", "phase2_energy"),
        ("not_started", "leg_travel"),
        ("allowed", "leg_travel"),
    ] {
        let (dir, url) = write_report(name, |h| h);
        for width in [1000, 420] {
            let run = dump_dom_at(&b, dir.path(), &url, width);
            assert_clean(&run);
            let dom = &run.stdout;
            assert_eq!(
                attr(dom, "class=\"failed-check\"", "data-check").as_deref(),
                Some(first),
                "{name}"
            );
            let rect: Vec<f64> = attr(dom, "class=\"failed-check\"", "data-rect")
                .unwrap_or_else(|| panic!("{name}: no layout of the first failed check"))
                .split(',')
                .map(|v| v.parse().unwrap())
                .collect();
            assert!(
                rect[2] > 50.0 && rect[3] > 10.0 && rect[1] >= 0.0,
                "{name} at {width} px: {rect:?}"
            );
            assert!(
                rect[1] + rect[3] <= 900.0,
                "{name} at {width} px: the first failed check ends at {} px, below the first 900 px",
                rect[1] + rect[3]
            );
        }
    }
}

#[test]
fn a_phone_does_not_scroll_sideways() {
    let Some(b) = browser() else { return };
    for name in ["completed", "stalled", "not_started", "allowed"] {
        let (dir, url) = write_report(name, |h| {
            // Open every collapsed table: they must fit too.
            h.replace("class=\"section\">", "class=\"section\" open>")
        });
        let run = dump_dom_at(&b, dir.path(), &url, 420);
        assert_clean(&run);
        let dom = &run.stdout;
        let client: u32 = attr(dom, "<body", "data-client-width")
            .unwrap()
            .parse()
            .unwrap();
        let scroll: u32 = attr(dom, "<body", "data-scroll-width")
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            (380..=420).contains(&client),
            "{name}: viewport {client} px"
        );
        assert!(
            scroll <= client,
            "{name}: the page is {scroll} px wide in a {client} px window"
        );
    }
    // The measure can fail: a 900 px wide element scrolls the page.
    let (dir, url) = write_report("completed", |h| {
        h.replace(
            "</footer>",
            "<div style=\"width:900px\">wide</div></footer>",
        )
    });
    let dom = dump_dom_at(&b, dir.path(), &url, 420).stdout;
    let scroll: u32 = attr(&dom, "<body", "data-scroll-width")
        .unwrap()
        .parse()
        .unwrap();
    assert!(scroll >= 900, "{scroll}");
}

#[test]
fn the_animation_says_when_a_force_check_fails() {
    let Some(b) = browser() else { return };
    let (_dir, url) = write_report("allowed", |h| h);
    let run = b.dump_dom(&format!("{url}#t=0.1"));
    assert_clean(&run);
    let status = text_of(&run.stdout, "id=\"status\"");
    assert!(status.contains("force check fails: "), "{status}");
    assert_eq!(
        attr(&run.stdout, "id=\"anim-svg\"", "data-failing").as_deref(),
        Some("1")
    );
    // Between the shaded intervals it does not (Phase I of cycle 0 passes at t = 0.4 s).
    let run = b.dump_dom(&format!("{url}#t=0.4"));
    assert_clean(&run);
    let status = text_of(&run.stdout, "id=\"status\"");
    assert!(!status.contains("force check fails"), "{status}");
}

#[test]
fn the_force_models_table_fits_at_1400_px() {
    let Some(b) = browser() else { return };
    for name in ["completed", "stalled", "allowed"] {
        let (dir, url) = write_report(name, |h| h);
        for width in [1400, 1000] {
            let run = dump_dom_at(&b, dir.path(), &url, width);
            assert_clean(&run);
            assert_eq!(
                attr(&run.stdout, "id=\"force-models\"", "data-fits").as_deref(),
                Some("1"),
                "{name} at {width} px: the force-models table is clipped"
            );
        }
    }
    // The measure can fail: a table wider than its box.
    let (dir, url) = write_report("completed", |h| {
        h.replace("</style>", "#force-models { width: 3000px; }\n</style>")
    });
    let run = dump_dom_at(&b, dir.path(), &url, 1400);
    assert_eq!(
        attr(&run.stdout, "id=\"force-models\"", "data-fits").as_deref(),
        Some("0")
    );
}
