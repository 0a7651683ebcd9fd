// URDF loading for pinocchio_bench.cpp, in its own translation unit compiled with
// PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION: the parser's instantiations come from the pin wheel's
// libpinocchio_parsers, so this file compiles in seconds; the timed algorithms stay header-only
// in pinocchio_bench.cpp (compiled with -O3 -march=native).
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <string>

void load_urdf_fixed_base(const std::string& path, pinocchio::Model& model) {
  pinocchio::urdf::buildModel(path, model);  // fixed base: the root link is the universe
}
