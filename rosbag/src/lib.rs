//! rosbag2 directories: `metadata.yaml` + `<name>_0.mcap` (`_1`, `_2`… when split) with the MCAP
//! `ros2` profile, `ros2msg` schemas carrying their full dependency text, `cdr` messages and
//! the `offered_qos_profiles` channel metadata, chunked with zstd or lz4 (docs/design.md
//! pitfalls).
//!
//! Written so that `ros2 bag`, Foxglove, Python `rosbags` and `mcap` read them; checked by
//! tests against `rosbags` and `mcap-ros2-support`.

mod bag_dir;
pub mod decode;
mod durable;
mod error;
mod file;
mod metadata;
mod parse;
pub mod qos;
pub mod reader;
pub mod reindex;
mod scan;
pub mod writer;

pub use decode::Decoded;
pub use file::FileStats;
pub use reader::{
    read_bag, read_mcap_bytes, Bag, BagMessage, FileSummary, ReadError, TopicSummary,
};
pub use reindex::{reindex, ReindexedFile};
pub use writer::{BagError, BagWriter, Compression, Split, TopicId, WriterOptions};
