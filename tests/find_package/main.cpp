// Uses the installed core: a kernel value, to show the headers are found and usable.
#include "partrans/core/kernels/kernels.hpp"
int main() { return partrans::M4Kernel::profile(0) == 1 ? 0 : 1; }
