# The instrument model as it comes from CAD or a scanner, made fit for the tracker: winding
# oriented outward, units in mm, the model frame checked (and fixed) about the cup.
tofnav_add_module(model
  SOURCES triangle_bvh.cpp mesh_patches.cpp orientation.cpp units.cpp cup_frame.cpp
          instrument_mesh.cpp
  DEPS tofnav::geometry tofnav::core Eigen3::Eigen)
