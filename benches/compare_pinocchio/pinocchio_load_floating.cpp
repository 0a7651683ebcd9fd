// URDF loading with a free-flyer root for pinocchio_floating.cpp, in its own translation unit
// compiled with PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION (the parser comes from the pin wheel's
// libpinocchio_parsers), like pinocchio_load.cpp for the fixed-base timer.
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <string>

void load_urdf_free_flyer(const std::string& path, pinocchio::Model& model) {
  pinocchio::urdf::buildModel(path, pinocchio::JointModelFreeFlyer(), model);
}
