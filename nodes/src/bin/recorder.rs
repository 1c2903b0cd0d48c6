//! `recorder` node binary: records a stage's topics into a rosbag2 directory (see
//! flexstage_nodes::recorder). `ros2 run`-style: `recorder --ros-args -r __ns:=/planar_3dof -p output:=bag`.

fn main() -> std::process::ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    flexstage_nodes::main_with("recorder", flexstage_nodes::recorder::run, &argv)
}
