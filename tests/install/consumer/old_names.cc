// Must not compile against the installed package: roterr's headers are
// "roterr/framework/diagram_builder.h", never "framework/diagram_builder.h".
#include "framework/diagram_builder.h"

int main() { return 0; }
