//! The `cnc_coarse_axis` role of a stage's node set; the stage comes from `--stage ID` or
//! `--ros-args -r __ns:=/ID` (default planar_3dof). See flexstage_nodes::launch.
fn main() -> std::process::ExitCode {
    flexstage_nodes::role_main("cnc_coarse_axis")
}
