//! Our RIHS01 hashes against rosidl_generator_type_description's own: the `*.json` type
//! descriptions the generator installed for the standard interface packages (PyPI wheels in
//! .venv) and for flexstage_msgs (colcon build of msgs/, scripts/install_ros_interfaces.sh).

use std::path::{Path, PathBuf};
use std::process::Command;

use flexstage_msgs::definitions::DEFINITIONS;
use flexstage_msgs::type_hash::{known_type_hash, type_hash};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .into()
}

/// The install prefixes holding `share/<pkg>/msg/*.{msg,json}`: the venv, and flexstage_msgs
/// built by colcon (the script is a no-op when the build is up to date).
fn prefixes() -> Vec<PathBuf> {
    let venv = workspace().join(".venv");
    assert!(
        venv.join("share/std_msgs/msg/Header.json").exists(),
        "{} lacks the ROS 2 wheels: run scripts/test.sh",
        venv.display()
    );
    let script = workspace().join("scripts/install_ros_interfaces.sh");
    let out = Command::new("bash").arg(&script).output().unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    vec![
        venv,
        workspace().join("target/colcon/install/flexstage_msgs"),
    ]
}

fn share_file(prefixes: &[PathBuf], type_name: &str, ext: &str) -> Option<PathBuf> {
    let (pkg, rest) = type_name.split_once('/')?;
    prefixes
        .iter()
        .map(|p| p.join("share").join(pkg).join(format!("{rest}.{ext}")))
        .find(|f| f.exists())
}

/// The generator's hash of `type_name` from its installed JSON file.
fn generator_hash(prefixes: &[PathBuf], type_name: &str) -> String {
    let f = share_file(prefixes, type_name, "json")
        .unwrap_or_else(|| panic!("no installed type description of {type_name}"));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    j["type_hashes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["type_name"] == type_name)
        .and_then(|h| h["hash_string"].as_str())
        .unwrap_or_else(|| panic!("{} has no hash of {type_name}", f.display()))
        .to_string()
}

#[test]
fn every_message_flexstage_uses_hashes_as_the_rosidl_generator_does() {
    let prefixes = prefixes();
    for (name, _) in DEFINITIONS {
        let full = name.replacen('/', "/msg/", 1);
        let ours = known_type_hash(&full).unwrap();
        assert_eq!(ours, generator_hash(&prefixes, &full), "{full}");
    }
}

/// The hashes of msgs/msg as `rosidl hash` gave them when issue 18 was filed (another run of
/// the generator, independent of this build).
#[test]
fn flexstage_msgs_hashes_are_the_issue_s_rosidl_hash_values() {
    for (t, h) in [
        (
            "ActuatorCommand",
            "5a45b3554cb7cc2166e16e064a7eeb4316607652fed610e4b4b84652b3c9907c",
        ),
        (
            "ActuatorState",
            "86d8fc7ca360f41e6dcde63e9b7a507d796d95e201c7d1f77d6e518d5de70dfe",
        ),
        (
            "SensorReadings",
            "ebfe69bf53da135c477d3381f89d5a20eac0ba50b6467970e1d9eea83d6a2aa8",
        ),
        (
            "TaskCommand",
            "48d653fbac4aa49b24b558585eadb16789b75fee003e83bbb7beb76c7bdc27fc",
        ),
    ] {
        let ours = known_type_hash(&format!("flexstage_msgs/msg/{t}")).unwrap();
        assert_eq!(ours, format!("RIHS01_{h}"), "{t}");
    }
}

/// The parser on every .msg of the standard packages installed (arrays, bounded strings and
/// sequences, constants, defaults, comments, same-package names), definitions read from the
/// installed .msg files themselves.
#[test]
fn every_installed_standard_msg_hashes_as_the_generator_does() {
    let prefixes = prefixes();
    let lookup =
        |n: &str| share_file(&prefixes, n, "msg").and_then(|f| std::fs::read_to_string(f).ok());
    let mut checked = 0;
    for pkg in [
        "builtin_interfaces",
        "std_msgs",
        "geometry_msgs",
        "sensor_msgs",
        "diagnostic_msgs",
        "rosgraph_msgs",
        "rcl_interfaces",
        "lifecycle_msgs",
        "type_description_interfaces",
    ] {
        let dir = prefixes[0].join("share").join(pkg).join("msg");
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().and_then(|x| x.to_str()) != Some("msg") {
                continue;
            }
            let full = format!("{pkg}/msg/{}", p.file_stem().unwrap().to_str().unwrap());
            let ours = type_hash(&full, &lookup).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(ours, generator_hash(&prefixes, &full), "{full}");
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} .msg files found");
}

#[test]
fn malformed_definitions_are_refused_naming_type_and_line() {
    let bad = [
        ("x/msg/A", "int32[3 a\n", "line 1"),
        ("x/msg/A", "float64 ok\nstring<=abc s\n", "line 2"),
        ("x/msg/A", "int32\n", "line 1"),
        ("x/msg/A", "Missing m\n", "x/msg/Missing"),
        ("x/A", "int32 a\n", "pkg/msg/Name"),
    ];
    for (name, text, needle) in bad {
        let lookup = |n: &str| (n == name).then(|| text.to_string());
        let e = type_hash(name, &lookup).unwrap_err().to_string();
        assert!(e.contains(needle), "{text:?}: {e}");
    }
}

/// The bag route (hash from a `ros2msg` schema text) gives the same hash as the definitions.
#[test]
fn schema_text_hashes_equal_definition_hashes() {
    use flexstage_msgs::definitions::schema_text;
    use flexstage_msgs::type_hash::schema_type_hash;
    for (name, _) in DEFINITIONS {
        let full = name.replacen('/', "/msg/", 1);
        let s = schema_text(name).unwrap();
        assert_eq!(
            schema_type_hash(&full, &s).unwrap(),
            known_type_hash(&full).unwrap(),
            "{full}"
        );
    }
}
