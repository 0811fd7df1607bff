// The pkmlab program: the command line of cli.cpp.
#include "experiments/cli/cli.hpp"

int main(int argc, char** argv) { return pkmlab::cli_main(argc, argv); }
