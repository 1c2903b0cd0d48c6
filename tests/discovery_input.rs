//! `flexstage discover` on hostile and odd input: every case gets a clear error naming the
//! place, or is accepted correctly (a BOM, `;`/tab separators, a jittered wall-clock record),
//! non-finite results are never printed as results, untrusted content is never echoed
//! unbounded, and implausible magnitudes get a warning.
//!
//! Release only (`cargo test --release --test discovery_input`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage_discovery_input_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn discover(stage: &str, data: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["discover", "--stage", stage, "--data"])
        .arg(data)
        .output()
        .expect("flexstage runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// One APA driven by a slow sine with a dither, read by a probe at its nominal gain (the
/// `apa` model's free stroke per volt), 1 kHz × 4 s, `fmt` writing each row.
fn apa_csv(path: &Path, header: &str, row: &dyn Fn(f64, f64, f64) -> String) {
    let gain = flexstage_core::actuator::apa::ApaParams::default();
    let g = gain.free_stroke_m() / (gain.voltage_max_v - gain.voltage_min_v);
    let mut s = format!("{header}\n");
    let mut prev = 60.0;
    let mut noise = Gauss(0x9e37_79b9_7f4a_7c15);
    for i in 0..4000 {
        let t = i as f64 * 1e-3;
        let u = 60.0
            + 40.0 * (2.0 * std::f64::consts::PI * 0.7 * t).sin()
            + 3.0 * (i as f64 * 1.7).sin();
        // The probe at t_i reads the command held since t_{i-1}, with 2 nm white noise.
        let y = g * prev + 2e-9 * noise.next();
        s.push_str(&row(t, u, y));
        s.push('\n');
        prev = u;
    }
    std::fs::write(path, s).unwrap();
}

/// A fixed-seed standard normal sequence (xorshift64* and Box–Muller): the test needs white
/// noise, not a dependency.
struct Gauss(u64);

impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

fn model_file(d: &Path, name: &str, edit: &dyn Fn(String) -> String) -> PathBuf {
    // The built-in apa model, written as a params file and edited.
    let m = flexstage_core::discovery::nominal::build("apa", &Default::default()).unwrap();
    let p = d.join(name);
    std::fs::write(&p, edit(m.to_yaml())).unwrap();
    p
}

#[test]
fn hostile_model_files_are_refused_naming_the_place() {
    let d = dir("models");
    let data = d.join("ok.csv");
    apa_csv(&data, "time,cmd:apa[V],meas:probe[m]", &|t, u, y| {
        format!("{t},{u},{y:e}")
    });
    let cases: [(&str, &dyn Fn(String) -> String, &str); 5] = [
        (
            "zeta_inf.yaml",
            &|s: String| s.replace("mode_zeta: 0.0", "mode_zeta: .inf"),
            "mode_zeta",
        ),
        (
            "nan_effect.yaml",
            &|s: String| {
                s.replace("effects: []", "effects:\n  - id: sensor_offset\n    component: probe\n    form: sensor_offset\n    params: [.nan]")
            },
            "not finite",
        ),
        (
            "unknown_effect.yaml",
            &|s: String| {
                s.replace("effects: []", "effects:\n  - id: warp_drive\n    component: probe\n    form: sensor_offset\n    params: [0.0]")
            },
            "unknown effect id",
        ),
        (
            "duplicate_actuator.yaml",
            &|s: String| {
                let i = s.find("  actuators:\n").unwrap() + "  actuators:\n".len();
                let j = s[i..].find("  sensors:").unwrap() + i;
                let block = s[i..j].to_string();
                format!("{}{}{}", &s[..j], block, &s[j..])
            },
            "listed twice",
        ),
        (
            "wrong_count.yaml",
            &|s: String| {
                s.replace("effects: []", "effects:\n  - id: drift\n    component: probe\n    form: drift\n    params: [1.0e-9]")
            },
            "parameters where its form takes 2",
        ),
    ];
    for (name, edit, want) in cases {
        let p = model_file(&d, name, edit);
        let o = discover(p.to_str().unwrap(), &data);
        let t = text(&o);
        assert!(!o.status.success(), "{name} accepted:\n{t}");
        assert!(t.contains(want), "{name}: no \"{want}\" in\n{t}");
    }
}

#[test]
fn hostile_data_is_refused_or_read_correctly() {
    let d = dir("data");
    // 1e300 commands: the replay is not finite; an error, never "NaN → NaN" as a result.
    let huge = d.join("huge.csv");
    apa_csv(&huge, "time,cmd:apa[V],meas:probe[m]", &|t, u, y| {
        format!("{t},{:e},{y:e}", u * 1e298)
    });
    let o = discover("apa", &huge);
    let t = text(&o);
    assert!(!o.status.success() || !t.contains("NaN"), "{t}");
    assert!(!t.contains("inf →") && !t.contains("NaN →"), "{t}");

    // A non-text file larger than the cap, and a small one with NUL bytes: refused without
    // echoing it (the large one is sparse: no disk is used).
    let big = d.join("big.csv");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len((1u64 << 30) + 1).unwrap();
    let o = discover("apa", &big);
    let t = text(&o);
    assert!(
        !o.status.success() && t.contains("bytes") && t.len() < 600,
        "{t}"
    );
    let bin = d.join("bin.csv");
    std::fs::write(
        &bin,
        [b'x'; 100]
            .iter()
            .chain(&[0u8; 100])
            .copied()
            .collect::<Vec<u8>>(),
    )
    .unwrap();
    let o = discover("apa", &bin);
    let t = text(&o);
    assert!(
        !o.status.success() && t.contains("not a text file") && t.len() < 600,
        "{t}"
    );

    // A BOM and a semicolon separator: read as the plain file is.
    let plain = d.join("plain.csv");
    apa_csv(&plain, "time,cmd:apa[V],meas:probe[m]", &|t, u, y| {
        format!("{t},{u},{y:e}")
    });
    let semi = d.join("semi.csv");
    apa_csv(
        &semi,
        "\u{feff}time;cmd:apa[V];meas:probe[m]",
        &|t, u, y| format!("{t};{u};{y:e}"),
    );
    let (a, b) = (discover("apa", &plain), discover("apa", &semi));
    assert!(
        a.status.success() && b.status.success(),
        "{}\n{}",
        text(&a),
        text(&b)
    );
    assert_eq!(a.stdout, b.stdout);

    // µm values labelled [m]: a warning naming the channel.
    let um = d.join("um_as_m.csv");
    apa_csv(&um, "time,cmd:apa[V],meas:probe[m]", &|t, u, y| {
        format!("{t},{u},{:e}", y * 1e6)
    });
    let t = text(&discover("apa", &um));
    assert!(t.contains("warning") && t.contains("meas:probe"), "{t}");

    // Jittered sample times (a wall-clock recording): resampled with a warning, not refused.
    let jit = d.join("jitter.csv");
    apa_csv(&jit, "time,cmd:apa[V],meas:probe[m]", &|t, u, y| {
        let j = if ((t * 1e3).round() as u64) % 4 == 1 {
            2e-4
        } else {
            0.0
        };
        format!("{},{u},{y:e}", t + j)
    });
    let o = discover("apa", &jit);
    let t = text(&o);
    assert!(o.status.success() && t.contains("resampled"), "{t}");
}

/// A clean record from an exact held-command simulation (here: the quasi-static APA gain
/// with the DAQ's convention, computed by hand above) is quiet: nothing named.
#[test]
fn clean_record_is_quiet() {
    let d = dir("clean");
    let p = d.join("clean.csv");
    apa_csv(&p, "time,cmd:apa[V],meas:probe[m]", &|t, u, y| {
        format!("{t},{u},{y:e}")
    });
    let o = discover("apa", &p);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("discrepancy detected: false"), "{t}");
}
