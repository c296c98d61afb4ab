#pragma once
// Oracle test programs (scipy, Blender) take the folder of the reference data as their first
// argument; tests/support/oracle_main.cpp stores it here.

#include <string>

namespace kinema::test {

/// The folder given on the command line, or "" when none was.
const std::string& oracle_dir();

}  // namespace kinema::test
