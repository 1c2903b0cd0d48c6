# The contract's test stage (stage id flexure_1dof, docs/adding_a_stage.md). SI units.
stage_sim:
  ros__parameters:
    damping_ratio: 0.02   # modal damping of the one mode [-]
    sample_time: 1.0e-4   # fixed step of the simulator [s]
