#include "aviary/cli/command.h"

int main(int argc, char** argv) { return aviary::cli::Main(argc, argv); }
