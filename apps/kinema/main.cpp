// The kinema command line: parses nothing itself, forwards to kinema::cli::run.
#include <iostream>
#include <string>
#include <vector>

#include "kinema/cli/app.hpp"

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  const std::vector<std::string> args(argv + 1, argv + argc);
  return kinema::cli::run(args, std::cin, std::cout, std::cerr);
}
