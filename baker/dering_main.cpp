// shdering: deringes a baked .ply or .vdb; the dering command of dering_command.h, which `shbake dering` runs too.
#include "dering_command.h"

int main(int argc, char** argv) { return shbake::dering_main(argc, argv); }
