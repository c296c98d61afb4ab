// Prints what Debian's urdfdom (liburdfdom-dev, the ROS URDF parser) reads from a URDF file, as
// one JSON document on stdout, for tests/oracle/urdfdom_tree.py: {"accepted": false} when
// urdf::parseURDFFile refuses it, else the robot's name, root link, every link's parent joint and
// inertial mass and centre, and every joint's type, parent and child link, origin (xyz and the
// quaternion urdfdom computes from rpy), axis as written, position limits and <mimic>, with all 17
// digits. Usage: urdfdom_model FILE.urdf. Not part of kinema: an oracle built only where urdfdom is
// installed (tests/oracles.cmake).
#include <urdf_parser/urdf_parser.h>

#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

nlohmann::ordered_json vector(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: urdfdom_model FILE.urdf\n";
    return 2;
  }
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(argv[1]);
  nlohmann::ordered_json doc;
  doc["accepted"] = model != nullptr;
  if (model == nullptr) {
    std::cout << doc.dump() << '\n';
    return 0;
  }
  doc["name"] = model->getName();
  doc["root"] = model->getRoot() != nullptr ? model->getRoot()->name : "";
  nlohmann::ordered_json links = nlohmann::ordered_json::object();
  for (const auto& [name, link] : model->links_) {
    nlohmann::ordered_json l;
    l["parent_joint"] = link->parent_joint != nullptr ? link->parent_joint->name : "";
    if (link->inertial != nullptr) {
      l["mass"] = link->inertial->mass;
      l["centre"] = vector(link->inertial->origin.position);
    }
    links[name] = l;
  }
  doc["links"] = links;
  nlohmann::ordered_json joints = nlohmann::ordered_json::object();
  for (const auto& [name, joint] : model->joints_) {
    nlohmann::ordered_json j;
    j["type"] = type_name(joint->type);
    j["parent"] = joint->parent_link_name;
    j["child"] = joint->child_link_name;
    const urdf::Pose& origin = joint->parent_to_joint_origin_transform;
    j["xyz"] = vector(origin.position);
    j["quaternion"] = {origin.rotation.w, origin.rotation.x, origin.rotation.y, origin.rotation.z};
    j["axis"] = vector(joint->axis);
    if (joint->limits != nullptr) j["limits"] = {joint->limits->lower, joint->limits->upper};
    if (joint->mimic != nullptr) {
      j["mimic"] = {{"joint", joint->mimic->joint_name},
                    {"multiplier", joint->mimic->multiplier},
                    {"offset", joint->mimic->offset}};
    }
    joints[name] = j;
  }
  doc["joints"] = joints;
  std::cout << doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  return 0;
}
