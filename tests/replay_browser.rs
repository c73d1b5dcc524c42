//! `replay.html`, the 3-D replay `spacearm simulate` writes: its size and
//! data for the 20-s capture (frames from the model's kinematics: the tips
//! hold the handles of the simulated target), and the page in a real
//! browser: headless Chromium screenshots at `#t=0` and `#t=10` are not
//! blank, differ where the scene is, and the console shows no error.
//!
//! Without `chromium` on the PATH the browser test fails when `CI` is set
//! (`.ci/run` installs it) and is skipped otherwise.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

const MAX_BYTES: u64 = 5 << 20;

/// The capture's output folder, simulated once for every test of this file.
fn capture_out() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay_browser/capture");
        let _ = std::fs::remove_dir_all(&dir);
        simulate(&["scenarios/capture.yaml", "--out", dir.to_str().unwrap()]);
        dir
    })
}

fn simulate(args: &[&str]) {
    let out = common::simulate(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The JSON data embedded in a replay page.
fn embedded_data(page: &Path) -> Value {
    let html = std::fs::read_to_string(page).unwrap();
    let open = r#"<script type="application/json" id="replay-data">"#;
    let start = html.find(open).expect("the data element") + open.len();
    let len = html[start..].find("</script>").expect("the data element is closed");
    serde_json::from_str(&html[start..start + len]).expect("the data is JSON")
}

fn vec3(pose: &Value) -> [f64; 3] {
    [0, 1, 2].map(|i| pose[i].as_f64().unwrap())
}

/// Where `local` (a point in a body whose pose is `pose`) is.
fn transform(pose: &Value, local: [f64; 3]) -> [f64; 3] {
    let p = vec3(pose);
    let [w, x, y, z] = [3, 4, 5, 6].map(|i| pose[i].as_f64().unwrap());
    // v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    let u = [x, y, z];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let uv = cross(u, local);
    let uuv = cross(u, uv);
    [0, 1, 2].map(|i| p[i] + local[i] + 2.0 * (w * uv[i] + uuv[i]))
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn the_capture_replay_is_small_and_holds_50_frames_a_second_of_the_simulated_robot() {
    let page = capture_out().join("replay.html");
    let bytes = std::fs::metadata(&page).expect("simulate writes replay.html").len();
    assert!(bytes < MAX_BYTES, "replay.html is {bytes} bytes");
    let data = embedded_data(&page);
    let frames = data["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 20 * 50 + 1, "frames of the 20-s capture at 50 Hz");
    for (i, f) in frames.iter().enumerate() {
        assert!((f["t"].as_f64().unwrap() - i as f64 * 0.02).abs() < 1e-9, "frame {i}");
        assert_eq!(f["links"].as_array().unwrap().len(), 12);
        assert_eq!(f["tips"].as_array().unwrap().len(), 2);
    }
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(capture_out().join("summary.json")).unwrap()).unwrap();
    let target = &data["target"];
    assert_eq!(target["grasp_time"], summary["time_to_grasp_s"]);
    // The robot's first joint sits on the front face of the base, as the description places it.
    let f0 = &frames[0];
    let shoulder = transform(&f0["base"], [0.75, 0.5, 0.0]);
    assert!(distance(vec3(&f0["links"][0]), shoulder) < 1e-4, "{shoulder:?}");
    // The handles start at the tips and the closed hands hold them: each tip
    // (forward kinematics of the recorded q) is where the simulated target
    // carries its handle, at t = 0 and long after the grasp.
    for f in [&frames[0], &frames[500]] {
        for arm in 0..2 {
            let handle = transform(&f["target"], vec3(&target["handles"][arm]));
            let gap = distance(vec3(&f["tips"][arm]), handle);
            assert!(gap < 5e-3, "t = {}: tip {arm} is {gap} m from its handle", f["t"]);
        }
    }
    let fired = frames
        .iter()
        .filter(|f| f["jets"].as_array().unwrap().iter().any(|j| j.as_f64() != Some(0.0)))
        .count();
    assert!(fired > 0, "the jets fire in the capture");
}

#[test]
fn a_plain_simulation_has_a_replay_without_target_and_no_replay_skips_it() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay_browser");
    let (with, without) = (root.join("static"), root.join("static_no_replay"));
    for dir in [&with, &without] {
        let _ = std::fs::remove_dir_all(dir);
    }
    simulate(&["scenarios/static_load.yaml", "--out", with.to_str().unwrap()]);
    simulate(&[
        "scenarios/static_load.yaml",
        "--out",
        without.to_str().unwrap(),
        "--no-replay",
    ]);
    let data = embedded_data(&with.join("replay.html"));
    assert!(data["target"].is_null());
    // 5 s logged every 1 ms, shown at 50 Hz.
    assert_eq!(data["frames"].as_array().unwrap().len(), 251);
    assert!(without.join("state.csv").exists());
    assert!(!without.join("replay.html").exists());
}

/// A screenshot and the console lines of the page at `url`.
struct Shot {
    pixels: Vec<[u8; 3]>,
    width: usize,
    console: Vec<String>,
}

fn screenshot(chromium: &str, url: &str, dir: &Path, name: &str) -> Shot {
    let file = dir.join(format!("{name}.png"));
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--virtual-time-budget=8000",
            "--window-size=800,600",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!(
            "--user-data-dir={}",
            dir.join(format!("profile-{name}")).display()
        ))
        .arg(format!("--screenshot={}", file.display()))
        .arg(url)
        .output()
        .expect("chromium runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(file.exists(), "{url}: no screenshot ({}): {stderr}", out.status);
    let console = stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(String::from)
        .collect();
    let decoder = png::Decoder::new(std::fs::File::open(&file).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = buf[..info.buffer_size()]
        .chunks(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Shot {
        pixels,
        width: info.width as usize,
        console,
    }
}

impl Shot {
    /// The pixels of rows `rows` (the scene, between the text at the top and the controls).
    fn rows(&self, rows: std::ops::Range<usize>) -> &[[u8; 3]] {
        &self.pixels[rows.start * self.width..rows.end * self.width]
    }
}

/// `chromium` if it runs; `None` (after saying why) to skip, a failure on CI.
fn chromium() -> Option<&'static str> {
    let found = Command::new("chromium")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if found {
        return Some("chromium");
    }
    let why = "`chromium` is not installed (apt-get install -y chromium; .ci/run installs it)";
    assert!(std::env::var_os("CI").is_none(), "{why}: the browser test cannot run");
    eprintln!("skipped: {why}");
    None
}

#[test]
fn the_capture_replay_renders_in_headless_chromium_at_two_moments() {
    let Some(chromium) = chromium() else { return };
    let page = capture_out().join("replay.html");
    let dir = tempfile::tempdir().unwrap();
    let url = |t: &str| format!("file://{}#t={t}", page.display());
    let shots = [("0", "0.000"), ("10", "10.000")].map(|(t, shown)| {
        let shot = screenshot(chromium, &url(t), dir.path(), &format!("t{t}"));
        let ready = format!("\"replay: ready, 1001 frames, showing t = {shown} s\"");
        assert!(
            shot.console.len() == 1 && shot.console[0].contains(&ready),
            "#t={t}: the console should hold only {ready}, it has {:#?}",
            shot.console
        );
        shot
    });
    let scene = 90..540;
    let background = [0x10, 0x14, 0x1c];
    for (shot, t) in shots.iter().zip(["0", "10"]) {
        let pixels = shot.rows(scene.clone());
        let drawn = pixels.iter().filter(|p| **p != background).count();
        assert!(
            drawn * 10 > pixels.len(),
            "#t={t}: only {drawn} of {} pixels are drawn",
            pixels.len()
        );
        let mut colours: Vec<_> = pixels.to_vec();
        colours.sort_unstable();
        colours.dedup();
        assert!(colours.len() > 100, "#t={t}: {} colours", colours.len());
    }
    let (a, b) = (shots[0].rows(scene.clone()), shots[1].rows(scene.clone()));
    let changed = a
        .iter()
        .zip(b)
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 16))
        .count();
    assert!(
        changed > 500,
        "the scene at t = 10 s differs from t = 0 in only {changed} pixels"
    );
}
