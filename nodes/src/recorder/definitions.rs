//! Message definitions the recorder knows, for the bag's `ros2msg` schemas (and so its
//! `topic_type_hash`): the compiled-in ones, then `<dir>/<pkg>/msg/<Name>.msg` under each
//! `--msg-path` directory, then `<prefix>/share/<pkg>/msg/<Name>.msg` under every
//! AMENT_PREFIX_PATH entry (installed interface packages, as rosbag2 finds them).

use std::path::PathBuf;

/// Where the `.msg` files are looked up, in order.
pub struct Definitions {
    /// Directories holding `<pkg>/msg/<Name>.msg`.
    roots: Vec<PathBuf>,
}

impl Definitions {
    /// `msg_paths` first, then `share/` of every AMENT_PREFIX_PATH entry.
    pub fn new(msg_paths: &[String]) -> Result<Self, String> {
        let mut roots = Vec::new();
        for d in msg_paths {
            let p = PathBuf::from(d);
            if !p.is_dir() {
                return Err(format!("msg_path {d}: not a directory"));
            }
            roots.push(p);
        }
        if let Ok(ament) = std::env::var("AMENT_PREFIX_PATH") {
            roots.extend(
                ament
                    .split(':')
                    .filter(|s| !s.is_empty())
                    .map(|s| PathBuf::from(s).join("share")),
            );
        }
        Ok(Definitions { roots })
    }

    /// The definition of `pkg/Name`, if known.
    pub fn definition(&self, name: &str) -> Option<String> {
        if let Some(d) = flexstage_msgs::definitions::definition(name) {
            return Some(d.to_string());
        }
        let (pkg, ty) = name.split_once('/')?;
        // A name is a path component, never a path.
        let ok =
            |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok(pkg) || !ok(ty) {
            return None;
        }
        self.roots
            .iter()
            .map(|r| r.join(pkg).join("msg").join(format!("{ty}.msg")))
            .find_map(|f| std::fs::read_to_string(f).ok())
    }

    /// The `ros2msg` schema of `pkg/msg/Name` with all its dependencies, or the name of the
    /// first type without a definition.
    pub fn schema(&self, type_name: &str) -> Result<String, String> {
        flexstage_msgs::definitions::schema_text_or_missing(
            &type_name.replacen("/msg/", "/", 1),
            &|n| self.definition(n),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn msg_path_definitions_are_found_with_their_dependencies() {
        let d = std::env::temp_dir().join(format!("flexstage-defs-{}", std::process::id()));
        std::fs::create_dir_all(d.join("my_pkg/msg")).unwrap();
        std::fs::write(d.join("my_pkg/msg/Inner.msg"), "float64 x\n").unwrap();
        std::fs::write(
            d.join("my_pkg/msg/Outer.msg"),
            "std_msgs/Header header\nInner[] inner\n",
        )
        .unwrap();
        let defs = Definitions::new(&[d.to_string_lossy().into()]).unwrap();
        let s = defs.schema("my_pkg/msg/Outer").unwrap();
        assert!(
            s.starts_with("std_msgs/Header header\nInner[] inner\n"),
            "{s}"
        );
        for dep in ["std_msgs/Header", "builtin_interfaces/Time", "my_pkg/Inner"] {
            assert_eq!(s.matches(&format!("MSG: {dep}\n")).count(), 1, "{dep}: {s}");
        }
        std::fs::write(d.join("my_pkg/msg/Broken.msg"), "Missing m\n").unwrap();
        assert_eq!(
            defs.schema("my_pkg/msg/Broken"),
            Err("my_pkg/Missing".into())
        );
        assert!(defs.definition("../etc/passwd").is_none());
        assert!(Definitions::new(&["/nonexistent/dir".into()]).is_err());
        let _ = std::fs::remove_dir_all(&d);
    }
}
